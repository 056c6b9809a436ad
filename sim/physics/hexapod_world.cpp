#include "sim/physics/hexapod_world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/physics/ode_support.hpp"

namespace hexapod {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// Contacts whose feedback we read: a generous bound, preallocated so Step() never allocates.
constexpr int kMaxFeedbackContacts = 256;

// What a geom is, stored in its user data so the near callback can tell robot from ground.
struct GeomTag {
  enum class Part { kGround, kBody, kCoxa, kFemur, kTibia };
  Part part = Part::kGround;
  int leg = -1;
  dBodyID body = nullptr;
  // ODE collides a cylinder with a heightfield through its triangles' planes only, which misses
  // a wide disc over small triangles. Boxes inscribed in the disc (whose corners ODE does test)
  // stand in for it against heightfields; the disc itself meets only the other ground geoms.
  bool heightfield = false;    ///< environment: this is the heightfield
  bool disc_stand_in = false;  ///< robot: a box inside the body disc, for heightfields only
  bool IsRobot() const { return part != Part::kGround; }
};

// Tag slots: body, 18 segments, then the environment's and the disc's stand-ins.
constexpr std::size_t kGroundTag = 1 + kLegCount * kJointsPerLeg;
constexpr std::size_t kFieldTag = kGroundTag + 1;
constexpr std::size_t kStandInTag = kFieldTag + 1;
constexpr int kDiscStandIns = 4;  // squares turned by 22.5°: together a 16-gon in the disc

Vector3d ToEigen(const dReal* v) { return {v[0], v[1], v[2]}; }

void SetPose(dBodyID body, const SegmentPose& pose) {
  dBodySetPosition(body, pose.position.x(), pose.position.y(), pose.position.z());
  const dQuaternion q = {pose.orientation.w(), pose.orientation.x(), pose.orientation.y(),
                         pose.orientation.z()};
  dBodySetQuaternion(body, q);
  dBodySetLinearVel(body, 0, 0, 0);
  dBodySetAngularVel(body, 0, 0, 0);
}

SegmentPose Compose(const SegmentPose& parent, const SegmentPose& child) {
  return {parent.position + parent.orientation * child.position,
          parent.orientation * child.orientation};
}

}  // namespace

void EnsureOdeForThisThread() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

std::string_view SolverName(Solver solver) { return solver == Solver::kStep ? "step" : "quick"; }

void PhysicsConfig::Validate() const {
  auto fail = [](const std::string& field, double value, const char* rule) {
    throw std::invalid_argument("physics." + field + " " + rule + ", got " + std::to_string(value));
  };
  if (!(dt_s > 0.0 && dt_s <= 0.05)) fail("dt_s", dt_s, "must be in (0, 0.05] s");
  if (quick_iterations < 1 || quick_iterations > 1000) {
    fail("quick_iterations", quick_iterations, "must be in 1..1000");
  }
  if (!std::isfinite(gravity_z)) fail("gravity_z", gravity_z, "must be finite");
  if (!(contact.mu >= 0.0 && std::isfinite(contact.mu)))
    fail("contact.mu", contact.mu, "must be >= 0");
  if (!(contact.soft_erp > 0.0 && contact.soft_erp <= 1.0)) {
    fail("contact.soft_erp", contact.soft_erp, "must be in (0, 1]");
  }
  if (!(contact.soft_cfm >= 0.0 && contact.soft_cfm < 1.0)) {
    fail("contact.soft_cfm", contact.soft_cfm, "must be in [0, 1)");
  }
  if (!(contact.bounce >= 0.0 && contact.bounce <= 1.0)) {
    fail("contact.bounce", contact.bounce, "must be in [0, 1]");
  }
  if (contact.max_contacts < 1 || contact.max_contacts > 16) {
    fail("contact.max_contacts", contact.max_contacts, "must be in 1..16");
  }
  if (!(contact_threshold_n >= 0.0 && std::isfinite(contact_threshold_n))) {
    fail("contact_threshold_n", contact_threshold_n, "must be >= 0");
  }
}

Attitude AttitudeOf(const Quaterniond& orientation) {
  // R = Rz(yaw)·Rx(pitch)·Ry(roll): column 1 is the body's forward (+Y) axis, row 2 gives roll.
  const Eigen::Matrix3d r = orientation.normalized().toRotationMatrix();
  Attitude a;
  a.pitch = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  a.yaw = std::atan2(-r(0, 1), r(1, 1));
  a.roll = std::atan2(-r(2, 0), r(2, 2));
  a.tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
  return a;
}

struct HexapodWorld::Impl {
  RobotSpec robot;
  PhysicsConfig config;
  TerrainGeometry terrain;

  std::unique_ptr<PrivateStepThreading> threading;  // outlives the world (destroyed in ~Impl)
  dWorldID world = nullptr;
  dSpaceID space = nullptr;      // the robot's geoms only: robot–robot pairs are never tested
  dSpaceID env_space = nullptr;  // static environment: plane, boxes, heightfield
  dHeightfieldDataID heightfield = nullptr;
  dJointGroupID contacts = nullptr;

  dBodyID body = nullptr;
  std::array<std::array<dBodyID, kJointsPerLeg>, kLegCount> segments{};  // coxa, femur, tibia
  std::array<dJointID, kJointCount> hinges{};
  std::vector<GeomTag> tags;  // stable addresses: sized once in the constructor

  std::array<double, kJointCount> torques{};
  std::array<double, kJointCount> applied{};

  // Per-step contact bookkeeping, preallocated.
  std::array<dJointFeedback, kMaxFeedbackContacts> feedback{};
  std::array<int, kMaxFeedbackContacts> feedback_leg{};
  int feedback_count = 0;
  bool body_touch = false;
  std::array<dContact, 16> scratch{};
  // The disc's stand-ins overlap, so a heightfield vertex inside several of them gives the
  // same contact several times: redundant constraints that make the LCP degenerate. Keep one.
  static constexpr int kMaxStandInContacts = 64;
  std::array<Vector3d, kMaxStandInContacts> stand_in_points{};
  int stand_in_count = 0;

  ~Impl() {
    if (contacts) dJointGroupDestroy(contacts);
    if (space) dSpaceDestroy(space);  // destroys its geoms too (cleanup mode on)
    if (env_space) dSpaceDestroy(env_space);
    if (heightfield) dGeomHeightfieldDataDestroy(heightfield);  // after its geom
    if (world) dWorldDestroy(world);                            // destroys bodies and joints
  }

  dBodyID MakeBody(double mass_kg, int direction, double radius, double length, bool capsule,
                   GeomTag tag, std::size_t tag_index) {
    dBodyID b = dBodyCreate(world);
    dMass m;
    if (capsule) {
      dMassSetCapsuleTotal(&m, mass_kg, direction, radius, length);
    } else {
      dMassSetCylinderTotal(&m, mass_kg, direction, radius, length);
    }
    dBodySetMass(b, &m);
    dGeomID g =
        capsule ? dCreateCapsule(space, radius, length) : dCreateCylinder(space, radius, length);
    dGeomSetBody(g, b);
    tag.body = b;
    tags[tag_index] = tag;
    dGeomSetData(g, &tags[tag_index]);
    return b;
  }

  void Build(const InitialPose& pose) {
    world = dWorldCreate();
    threading = std::make_unique<PrivateStepThreading>(world);
    space = dSimpleSpaceCreate(nullptr);
    env_space = dHashSpaceCreate(nullptr);
    // A higher sublevel makes dSpaceCollide2 walk the environment's geoms and pass the robot's
    // space as one geom: each box is tested against the robot's overall bounding box first,
    // and only nearby ones against its 19 segments.
    dSpaceSetSublevel(env_space, 1);
    contacts = dJointGroupCreate(0);
    dWorldSetGravity(world, 0, 0, config.gravity_z);
    dWorldSetERP(world, config.world_erp);
    dWorldSetCFM(world, config.world_cfm);
    dWorldSetQuickStepNumIterations(world, config.quick_iterations);
    dWorldSetAutoDisableFlag(world, 0);

    tags.resize(kStandInTag + kDiscStandIns);
    tags[kGroundTag] = GeomTag{GeomTag::Part::kGround, -1, nullptr};
    tags[kFieldTag] = GeomTag{GeomTag::Part::kGround, -1, nullptr, true, false};
    BuildEnvironment(&tags[kGroundTag], &tags[kFieldTag]);

    // Build everything in the reference pose (all joint angles zero) around the origin, so that
    // ODE records that pose as every hinge's zero; then move the bodies to the initial pose.
    body = MakeBody(robot.body_mass_kg, 3, robot.body_radius_m, robot.body_thickness_m, false,
                    {GeomTag::Part::kBody, -1, nullptr}, 0);
    SetPose(body, SegmentPose{});
    for (int leg = 0; leg < kLegCount; ++leg) {
      const std::size_t base = 1 + leg * kJointsPerLeg;
      auto& seg = segments[leg];
      seg[0] = MakeBody(robot.coxa_mass_kg, 3, robot.coxa_radius_m, robot.coxa_length_m, false,
                        {GeomTag::Part::kCoxa, leg, nullptr}, base + 0);
      seg[1] = MakeBody(robot.femur_mass_kg, 3, robot.femur_radius_m,
                        robot.femur_length_m - 2 * robot.femur_radius_m, true,
                        {GeomTag::Part::kFemur, leg, nullptr}, base + 1);
      seg[2] = MakeBody(robot.tibia_mass_kg, 3, robot.tibia_radius_m,
                        robot.tibia_length_m - 2 * robot.tibia_radius_m, true,
                        {GeomTag::Part::kTibia, leg, nullptr}, base + 2);
      const LegKinematics k = robot.Leg(leg, LegAngles{});
      SetPose(seg[0], k.coxa);
      SetPose(seg[1], k.femur);
      SetPose(seg[2], k.tibia);
      // body1 = the distal segment: the hinge angle is then its rotation about the axis and a
      // positive torque drives it positively (pitfalls.md: attach order decides every sign).
      const std::array<dBodyID, 3> parent = {body, seg[0], seg[1]};
      const std::array<Vector3d, 3> anchor = {k.hip1, k.hip2, k.knee};
      const std::array<Vector3d, 3> axis = {k.hip1_axis, k.hip2_axis, k.knee_axis};
      for (int j = 0; j < kJointsPerLeg; ++j) {
        dJointID h = dJointCreateHinge(world, nullptr);
        dJointAttach(h, seg[j], parent[j]);
        dJointSetHingeAnchor(h, anchor[j].x(), anchor[j].y(), anchor[j].z());
        dJointSetHingeAxis(h, axis[j].x(), axis[j].y(), axis[j].z());
        hinges[JointIndex(leg, static_cast<JointKind>(j))] = h;
      }
    }
    if (heightfield != nullptr) {
      const double side = std::sqrt(2.0) * robot.body_radius_m;
      for (int k = 0; k < kDiscStandIns; ++k) {
        dGeomID g = dCreateBox(space, side, side, robot.body_thickness_m);
        dGeomSetBody(g, body);
        dMatrix3 r;
        dRFromAxisAndAngle(r, 0, 0, 1, k * std::numbers::pi / (2 * kDiscStandIns));
        dGeomSetOffsetRotation(g, r);
        tags[kStandInTag + k] = GeomTag{GeomTag::Part::kBody, -1, body, false, true};
        dGeomSetData(g, &tags[kStandInTag + k]);
      }
    }
    PlaceRobot(pose);
  }

  // The ground plane (flat: exactly as before terrain existed), plus the terrain's geoms.
  void BuildEnvironment(GeomTag* ground, GeomTag* field) {
    dGeomSetData(dCreatePlane(env_space, 0, 0, 1, terrain.plane_z_m), ground);
    for (const TerrainBox& b : terrain.boxes) {
      dGeomID g = dCreateBox(env_space, b.size_m, b.size_m, b.height_m);
      dGeomSetPosition(g, b.x_m, b.y_m, 0.5 * b.height_m);
      dMatrix3 r;
      dRFromAxisAndAngle(r, 0, 0, 1, b.yaw_rad);
      dGeomSetRotation(g, r);
      dGeomSetData(g, ground);
    }
    const HeightGrid& grid = terrain.grid;
    if (grid.nx >= 2 && grid.ny >= 2) {
      // ODE's heightfield is Y-up, centred on its position, sample (ix, iz) at local
      // (ix·dx − W/2, h, iz·dz − D/2). Turning it +90° about X puts heights along world +Z and
      // local z along world −Y, so local row iz is our row ny − 1 − iz.
      std::vector<double> samples(grid.z_m.size());
      for (int iz = 0; iz < grid.ny; ++iz) {
        const auto src = grid.z_m.begin() + static_cast<std::ptrdiff_t>(grid.ny - 1 - iz) * grid.nx;
        std::copy(src, src + grid.nx, samples.begin() + static_cast<std::ptrdiff_t>(iz) * grid.nx);
      }
      const auto [lo, hi] = std::minmax_element(grid.z_m.begin(), grid.z_m.end());
      heightfield = dGeomHeightfieldDataCreate();
      dGeomHeightfieldDataBuildDouble(heightfield, samples.data(), 1, grid.Width(), grid.Depth(),
                                      grid.nx, grid.ny, 1.0, 0.0, 1.0, 0);
      dGeomHeightfieldDataSetBounds(heightfield, *lo, *hi);
      dGeomID g = dCreateHeightfield(env_space, heightfield, 1);
      dGeomSetPosition(g, grid.x0_m + 0.5 * grid.Width(), grid.y0_m + 0.5 * grid.Depth(), 0.0);
      dMatrix3 r;
      dRFromAxisAndAngle(r, 1, 0, 0, 0.5 * std::numbers::pi);
      dGeomSetRotation(g, r);
      dGeomSetData(g, field);
    }
  }

  // Moves every body to the initial pose, keeping the hinge zeros recorded above.
  void PlaceRobot(const InitialPose& pose) {
    SegmentPose base{pose.body_position, Quaterniond::Identity()};
    if (pose.rest_on_ground) {
      // Lowest point of the body disc and of every segment's surface in the body frame.
      double lowest = -0.5 * robot.body_thickness_m;
      for (int leg = 0; leg < kLegCount; ++leg) {
        const LegKinematics k = robot.Leg(leg, pose.legs[leg]);
        const double tibia_end =
            k.tibia.position.z() - std::abs((k.tibia.orientation * Vector3d::UnitZ()).z()) *
                                       (0.5 * robot.tibia_length_m - robot.tibia_radius_m);
        lowest = std::min({lowest, tibia_end - robot.tibia_radius_m,
                           k.knee.z() - robot.femur_radius_m, k.hip2.z() - robot.coxa_radius_m});
      }
      base.position.z() = -lowest + 1e-4;
    }
    SetPose(body, base);
    for (int leg = 0; leg < kLegCount; ++leg) {
      const LegKinematics k = robot.Leg(leg, pose.legs[leg]);
      SetPose(segments[leg][0], Compose(base, k.coxa));
      SetPose(segments[leg][1], Compose(base, k.femur));
      SetPose(segments[leg][2], Compose(base, k.tibia));
    }
  }

  static void NearCallback(void* data, dGeomID a, dGeomID b) {
    // The robot's space arrives here as one geom whose bounding box overlaps an environment
    // geom: descend into it.
    if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
      dSpaceCollide2(a, b, data, &Impl::NearCallback);
      return;
    }
    static_cast<Impl*>(data)->Collide(a, b);
  }

  void Collide(dGeomID a, dGeomID b) {
    const auto* ta = static_cast<const GeomTag*>(dGeomGetData(a));
    const auto* tb = static_cast<const GeomTag*>(dGeomGetData(b));
    if (ta == nullptr || tb == nullptr) return;
    // Only robot–environment pairs come here (separate spaces); keep the guard anyway: robot
    // segments overlap at every joint by construction and ground geoms never move.
    if (ta->IsRobot() == tb->IsRobot()) return;
    if (!ta->IsRobot()) {
      std::swap(a, b);
      std::swap(ta, tb);
    }
    if (ta->part == GeomTag::Part::kBody && ta->disc_stand_in != tb->heightfield) return;
    const int max = std::min<int>(config.contact.max_contacts, static_cast<int>(scratch.size()));
    const int n = dCollide(a, b, max, &scratch[0].geom, sizeof(dContact));
    for (int i = 0; i < n; ++i) {
      dContact& c = scratch[i];
      if (ta->disc_stand_in && !KeepStandInContact(ToEigen(c.geom.pos))) continue;
      c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      if (config.contact.bounce > 0.0) c.surface.mode |= dContactBounce;
      c.surface.mu = config.contact.mu;
      c.surface.soft_erp = config.contact.soft_erp;
      c.surface.soft_cfm = config.contact.soft_cfm;
      c.surface.bounce = config.contact.bounce;
      c.surface.bounce_vel = config.contact.bounce_vel;
      dJointID joint = dJointCreateContact(world, contacts, &c);
      // The robot's body goes first so that feedback f1 is the force on the robot. ODE's
      // contact normal points from geom2 into geom1; a and b were swapped to match.
      dJointAttach(joint, ta->body, dGeomGetBody(b));
      if (ta->part == GeomTag::Part::kTibia && feedback_count < kMaxFeedbackContacts) {
        dJointSetFeedback(joint, &feedback[feedback_count]);
        feedback_leg[feedback_count] = ta->leg;
        ++feedback_count;
      } else if (ta->part == GeomTag::Part::kBody) {
        body_touch = true;
      }
    }
  }

  bool KeepStandInContact(const Vector3d& p) {
    for (int i = 0; i < stand_in_count; ++i) {
      if ((stand_in_points[i] - p).squaredNorm() < 1e-6) return false;  // within 1 mm
    }
    if (stand_in_count == kMaxStandInContacts) return false;
    stand_in_points[stand_in_count++] = p;
    return true;
  }

  void Step() {
    for (int j = 0; j < kJointCount; ++j) {
      dJointAddHingeTorque(hinges[j], torques[j]);
      applied[j] = torques[j];
    }
    feedback_count = 0;
    stand_in_count = 0;
    body_touch = false;
    dJointGroupEmpty(contacts);
    dSpaceCollide2(reinterpret_cast<dGeomID>(space), reinterpret_cast<dGeomID>(env_space), this,
                   &Impl::NearCallback);
    if (config.solver == Solver::kStep) {
      dWorldStep(world, config.dt_s);
    } else {
      dWorldQuickStep(world, config.dt_s);
    }
    // Feedback stays valid until the group is emptied at the start of the next step.
  }
};

HexapodWorld::HexapodWorld(const RobotSpec& robot, const PhysicsConfig& config,
                           const InitialPose& pose, const TerrainSpec& terrain)
    : impl_(std::make_unique<Impl>()) {
  robot.Validate();
  config.Validate();
  impl_->terrain = GenerateTerrain(terrain);  // validates it
  EnsureOdeForThisThread();
  impl_->robot = robot;
  impl_->config = config;
  {
    // QuickStep reorders constraints with ODE's process-global RNG: seed it per world. Worlds
    // built on several threads at once must not write it at the same time.
    static std::mutex rng_mutex;
    const std::lock_guard lock(rng_mutex);
    dRandSetSeed(config.seed);
  }
  impl_->Build(pose);
}

HexapodWorld::~HexapodWorld() = default;

void HexapodWorld::SetJointTorques(const std::array<double, kJointCount>& torques) {
  impl_->torques = torques;
}

void HexapodWorld::Step() { impl_->Step(); }

const RobotSpec& HexapodWorld::robot() const { return impl_->robot; }
const PhysicsConfig& HexapodWorld::config() const { return impl_->config; }
const TerrainGeometry& HexapodWorld::terrain() const { return impl_->terrain; }

RobotPose HexapodWorld::Pose() const {
  const auto read = [](dBodyID b) {
    const dReal* q = dBodyGetQuaternion(b);
    return SegmentPose{ToEigen(dBodyGetPosition(b)), Quaterniond(q[0], q[1], q[2], q[3])};
  };
  RobotPose pose = RobotShapes(impl_->robot);
  pose.body.pose = read(impl_->body);
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int s = 0; s < kJointsPerLeg; ++s) {
      pose.segments[leg * kJointsPerLeg + s].pose = read(impl_->segments[leg][s]);
    }
  }
  return pose;
}

void HexapodWorld::ReadSensors(SensorFrame& out) const {
  const Impl& w = *impl_;
  for (int j = 0; j < kJointCount; ++j) {
    out.angle[j] = dJointGetHingeAngle(w.hinges[j]);
    out.rate[j] = dJointGetHingeAngleRate(w.hinges[j]);
    out.applied_torque[j] = w.applied[j];
  }
  for (auto& f : out.foot_force) f.setZero();
  for (int i = 0; i < w.feedback_count; ++i) {
    out.foot_force[w.feedback_leg[i]] += ToEigen(w.feedback[i].f1);
  }
  for (int leg = 0; leg < kLegCount; ++leg) {
    out.foot_contact[leg] = out.foot_force[leg].z() > w.config.contact_threshold_n;
    // Tibia tip: half a segment along the tibia's local +Z from its centre.
    dVector3 tip;
    dBodyGetRelPointPos(w.segments[leg][2], 0, 0, 0.5 * w.robot.tibia_length_m, tip);
    out.foot_position[leg] = ToEigen(tip);
  }
  out.body_position = ToEigen(dBodyGetPosition(w.body));
  const dReal* q = dBodyGetQuaternion(w.body);
  out.body_orientation = Quaterniond(q[0], q[1], q[2], q[3]);
  out.body_attitude = AttitudeOf(out.body_orientation);
  out.body_velocity = ToEigen(dBodyGetLinearVel(w.body));
  out.body_angular_velocity = ToEigen(dBodyGetAngularVel(w.body));
  out.body_ground_contact = w.body_touch;

  // Centre of mass and the fastest segment, over all 19 bodies.
  Vector3d moment = w.robot.body_mass_kg * out.body_position;
  double speed = out.body_velocity.norm();
  double spin = out.body_angular_velocity.norm();
  bool finite = std::isfinite(speed) && std::isfinite(spin);
  const std::array<double, 3> masses = {w.robot.coxa_mass_kg, w.robot.femur_mass_kg,
                                        w.robot.tibia_mass_kg};
  for (const auto& leg : w.segments) {
    for (int s = 0; s < kJointsPerLeg; ++s) {
      moment += masses[s] * ToEigen(dBodyGetPosition(leg[s]));
      const double v = ToEigen(dBodyGetLinearVel(leg[s])).norm();
      const double w_norm = ToEigen(dBodyGetAngularVel(leg[s])).norm();
      finite = finite && std::isfinite(v) && std::isfinite(w_norm);
      speed = std::max(speed, v);
      spin = std::max(spin, w_norm);
    }
  }
  out.center_of_mass = moment / w.robot.TotalMassKg();
  // std::max drops NaN: report it explicitly so the divergence watch sees it.
  out.max_segment_speed = finite ? speed : std::numeric_limits<double>::quiet_NaN();
  out.max_segment_spin = finite ? spin : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hexapod
