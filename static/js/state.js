// What the page is looking at: the signed-in user, the current session and its latest
// documents. Panels read it; only sessions.js and session-stream.js write it.

export const state = {
  me: null,            // {name, role}
  sessionId: null,     // the session shown
  session: null,       // its Session document (latest ack / REST answer)
  robot: null,         // hello.robot: joint names etc.
  telemetry: null,     // the latest telemetry message
  joints: null,        // GET .../joints answer (controllers with gains)
  models: [],          // the model library
};

export const JOINT_KINDS = ['hip1', 'hip2', 'knee'];
export const LEGS = [0, 1, 2, 3, 4, 5];
export const LEG_NAMES = ['front left', 'front right', 'right', 'rear right', 'rear left', 'left'];
export const JOINT_NAMES = LEGS.flatMap((l) => JOINT_KINDS.map((k) => `leg${l}.${k}`));
