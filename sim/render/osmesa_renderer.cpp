// Fixed-function OpenGL on OSMesa: the only file of the project that includes GL.
//
// What a frame costs on llvmpipe (measured while choosing, in wall-clock time; instructions
// counted with callgrind mislead here): every triangle (clipping, set-up, binning, the blocks
// along its edges), every layer of pixels and how much work each pixel takes (interpolation,
// texturing), the depth buffer where it is on, clearing it, and fog. So: the robot and the
// arrows are one batched draw each of meshes transformed on the CPU, as coarse as their size in
// the frame allows; the shadow a few flat outlines, marked off by the alpha channel instead of a
// stencil; the ground flat-shaded checker squares near the robot, a textured ring fading into a
// horizon-coloured haze through vertex colours, no fog; terrain is display lists in tiles, culled
// to the view, coarser far away, fogged only beyond the fog's start. On flat ground seen from
// above, the ground and what lies on it are drawn first without the depth test and the robot
// over them, in a slice of the depth range of its own (the depth buffer is cleared once every
// 255 frames); elsewhere opaque parts are drawn nearest first so that hidden pixels fail the
// depth test early.

#include "sim/render/osmesa_renderer.hpp"

#define GL_GLEXT_PROTOTYPES  // glBlendFuncSeparate (OpenGL 1.4), which libOSMesa exports
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hexapod::render {
namespace {

using Eigen::Affine3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kPi = std::numbers::pi;

// Drawing constants (metres unless stated).
// The robot's round parts get as many sides as keep each facet within kFacetErrorPx of the true
// outline at their size in the frame, from these levels (at 640×480 with the follow camera: the
// legs, 3–6 px in radius, 6 or 8 sides; the feet 8 or 12; the body, ≈ 100 px, 32).
constexpr int kSideLevels[] = {6, 8, 12, 16, 24, 32, 48, 64};
constexpr double kFacetErrorPx = 0.5;
constexpr int kArrowSides = 8;
constexpr double kCheckerM = 0.5;
constexpr int kCheckerHalfCells = 12;  // squares drawn up to 6 m from the robot
// Distance fog fades far terrain into the haze the ground fades into. It starts beyond the near
// checker squares (the robot and everything near it are drawn without: fog costs per pixel).
constexpr double kFogMarginM = 2.0;  // between the near squares' far corner and the fog
constexpr double kFogDepthM = 30.0;  // from no fog to all fog
constexpr double kTerrainDrawRadiusM = 30.0;
constexpr double kFieldNearM = 5.0;       // height-field tiles this close get the finer mesh
constexpr double kBoxDrawRadiusM = 12.0;  // terrain boxes (0.2 m) are specks beyond
constexpr double kBoxTileM = 4.0;         // terrain boxes are drawn in tiles of this side
constexpr double kTrailLiftM = 0.012;
constexpr float kTrailWidthPx = 3.0f;
constexpr double kForceMetresPerNewton = 0.006;  // standing: 15.7 N → 9 cm
constexpr double kForceMaxLengthM = 0.8;
constexpr double kForceMinNewton = 1.0;
constexpr double kArrowShaftRadiusM = 0.007;
constexpr double kArrowHeadRadiusM = 0.018;
constexpr float kFootGlow = 0.4f;
constexpr double kFootRadiusScale = 1.6;   // foot ball radius / tibia radius
constexpr double kGhostRadiusScale = 0.6;  // thinner: hidden inside a segment on target
constexpr float kShadowAlpha = 0.35f;
// What the shadow may darken carries this alpha: the ground and what lies on it (see DrawShadow).
constexpr float kShadowableAlpha = 1.0f - kShadowAlpha;
constexpr double kShadowLiftM = 0.003;

// The light: mostly from above, a little from behind on the left (seen by the default camera, so
// shadows fall to the front right, in view); a dim fill from the other side keeps shaded faces
// readable. Together they light a surface facing straight up with exactly 1.0, so up-facing
// surfaces show their palette colour: the ground is drawn unlit in it.
const Vector3d kKeyLight = Vector3d(-0.5, -0.35, 0.8).normalized();
const Vector3d kFillLight = Vector3d(0.6, 0.5, 0.35).normalized();
constexpr float kKeyAmbient = 0.38f;
constexpr float kFillDiffuse = 0.15f;
const float kKeyDiffuse =
    static_cast<float>((1.0 - kKeyAmbient - kFillDiffuse * kFillLight.z()) / kKeyLight.z());

void Colour(Rgb c, float alpha = 1.0f) {
  glColor4f(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, alpha);
}

// --- meshes on the CPU, batched into one draw call -----------------------------------------

/// A unit solid as indexed triangles (counter-clockwise seen from outside), normals unit.
struct Mesh {
  std::vector<Vector3d> position, normal;
  std::vector<GLuint> index;

  GLuint Add(const Vector3d& p, const Vector3d& n) {
    position.push_back(p);
    normal.push_back(n);
    return static_cast<GLuint>(position.size() - 1);
  }
  void Triangle(GLuint a, GLuint b, GLuint c) { index.insert(index.end(), {a, b, c}); }
  void Quad(GLuint a, GLuint b, GLuint c, GLuint d) {  // a b c d counter-clockwise
    Triangle(a, b, c);
    Triangle(a, c, d);
  }
};

// Radius 1 along Z, z in [-0.5, 0.5]; optional flat caps.
Mesh CylinderMesh(int sides, bool caps) {
  Mesh m;
  for (int i = 0; i <= sides; ++i) {
    const double a = 2.0 * kPi * i / sides;
    const Vector3d n(std::cos(a), std::sin(a), 0.0);
    m.Add(n + Vector3d(0, 0, -0.5), n);
    m.Add(n + Vector3d(0, 0, 0.5), n);
  }
  for (int i = 0; i < sides; ++i) {
    const GLuint b0 = 2 * i, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    m.Quad(b0, b1, t1, t0);
  }
  if (!caps) return m;
  for (const double z : {0.5, -0.5}) {
    const Vector3d n(0.0, 0.0, z > 0 ? 1.0 : -1.0);
    const GLuint centre = m.Add(Vector3d(0.0, 0.0, z), n);
    const GLuint first = centre + 1;
    for (int i = 0; i <= sides; ++i) {
      const double a = 2.0 * kPi * i / sides;
      m.Add(Vector3d(std::cos(a), std::sin(a), z), n);
    }
    for (int i = 0; i < sides; ++i) {
      if (z > 0) {
        m.Triangle(centre, first + i, first + i + 1);
      } else {
        m.Triangle(centre, first + i + 1, first + i);
      }
    }
  }
  return m;
}

// Radius 1, z >= 0: rings of quads, then triangles up to one pole vertex (a last ring of quads
// would be half degenerate triangles, each still transformed and set up).
Mesh HemisphereMesh(int sides, int stacks) {
  Mesh m;
  for (int k = 0; k < stacks; ++k) {
    const double p = 0.5 * kPi * k / stacks;
    for (int i = 0; i <= sides; ++i) {
      const double a = 2.0 * kPi * i / sides;
      const Vector3d n(std::cos(p) * std::cos(a), std::cos(p) * std::sin(a), std::sin(p));
      m.Add(n, n);
    }
  }
  const GLuint pole = m.Add(Vector3d::UnitZ(), Vector3d::UnitZ());
  const auto at = [&](int k, int i) { return static_cast<GLuint>(k * (sides + 1) + i); };
  for (int k = 0; k < stacks; ++k) {
    for (int i = 0; i < sides; ++i) {
      if (k + 1 < stacks) {
        m.Quad(at(k, i), at(k, i + 1), at(k + 1, i + 1), at(k + 1, i));
      } else {
        m.Triangle(at(k, i), at(k, i + 1), pole);
      }
    }
  }
  return m;
}

// Base (radius 1) at z = 0, apex at z = 1, with its base cap.
Mesh ConeMesh(int sides) {
  Mesh m;
  const double k = 1.0 / std::sqrt(2.0);
  for (int i = 0; i < sides; ++i) {
    const double a0 = 2.0 * kPi * i / sides, a1 = 2.0 * kPi * (i + 1) / sides;
    const double am = 0.5 * (a0 + a1);
    const GLuint apex = m.Add({0, 0, 1}, k * Vector3d(std::cos(am), std::sin(am), 1.0));
    const GLuint b0 =
        m.Add({std::cos(a0), std::sin(a0), 0}, k * Vector3d(std::cos(a0), std::sin(a0), 1.0));
    const GLuint b1 =
        m.Add({std::cos(a1), std::sin(a1), 0}, k * Vector3d(std::cos(a1), std::sin(a1), 1.0));
    m.Triangle(b0, b1, apex);
  }
  const GLuint centre = m.Add({0, 0, 0}, {0, 0, -1});
  for (int i = 0; i <= sides; ++i) {
    const double a = 2.0 * kPi * i / sides;
    m.Add({std::cos(a), std::sin(a), 0}, {0, 0, -1});
  }
  for (int i = 0; i < sides; ++i) m.Triangle(centre, centre + 2 + i, centre + 1 + i);
  return m;
}

// Sides 1, centred on the origin.
Mesh CubeMesh() {
  Mesh m;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {1.0, -1.0}) {
      Vector3d n = Vector3d::Zero();
      n[axis] = sign;
      // u × v = n: the corners run counter-clockwise seen from outside.
      const Vector3d u = n.unitOrthogonal(), v = n.cross(u);
      const GLuint a = m.Add(0.5 * (n - u - v), n), b = m.Add(0.5 * (n + u - v), n);
      const GLuint c = m.Add(0.5 * (n + u + v), n), d = m.Add(0.5 * (n - u + v), n);
      m.Quad(a, b, c, d);
    }
  }
  return m;
}

/// Vertices of many solids drawn with one glDrawElements. Reused frame after frame: once its
/// vectors have grown, adding allocates nothing.
struct Batch {
  std::vector<float> position, normal;
  std::vector<std::uint8_t> rgba;
  std::vector<GLuint> index;

  void Clear() {
    position.clear();
    normal.clear();
    rgba.clear();
    index.clear();
  }
  bool empty() const { return index.empty(); }

  /// `mesh` moved by `transform` (any affine map: normals follow its inverse transpose).
  void Add(const Mesh& mesh, const Affine3d& transform, Rgb colour, std::uint8_t alpha = 255) {
    const auto base = static_cast<GLuint>(position.size() / 3);
    const Eigen::Matrix3d normal_map = transform.linear().inverse().transpose();
    for (std::size_t v = 0; v < mesh.position.size(); ++v) {
      const Vector3d p = transform * mesh.position[v];
      const Vector3d n = (normal_map * mesh.normal[v]).normalized();
      position.insert(position.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())});
      normal.insert(normal.end(), {static_cast<float>(n.x()), static_cast<float>(n.y()),
                                   static_cast<float>(n.z())});
      rgba.insert(rgba.end(), {colour.r, colour.g, colour.b, alpha});
    }
    for (const GLuint i : mesh.index) index.push_back(base + i);
  }

  /// A convex polygon (`ring` indexes `points`, in order) as a fan of triangles, unlit: for
  /// positions-only draws.
  void AddFan(const std::vector<Vector3d>& points, const std::vector<int>& ring) {
    if (ring.size() < 3) return;
    const auto base = static_cast<GLuint>(position.size() / 3);
    for (const int i : ring) {
      const Vector3d& p = points[i];
      position.insert(position.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())});
      normal.insert(normal.end(), {0.0f, 0.0f, 1.0f});
      rgba.insert(rgba.end(), {0, 0, 0, 255});
    }
    for (std::size_t k = 1; k + 1 < ring.size(); ++k) {
      index.insert(index.end(),
                   {base, base + static_cast<GLuint>(k), base + static_cast<GLuint>(k + 1)});
    }
  }

  /// One draw call. `lit`: with normals and per-vertex colours; otherwise positions only, in the
  /// colour in force.
  void Draw(bool lit) const {
    if (empty()) return;
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, position.data());
    if (lit) {
      glEnableClientState(GL_NORMAL_ARRAY);
      glNormalPointer(GL_FLOAT, 0, normal.data());
      glEnableClientState(GL_COLOR_ARRAY);
      glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba.data());
    }
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(index.size()), GL_UNSIGNED_INT, index.data());
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
  }
};

/// The unit meshes of the robot at one level of detail.
struct SolidMeshes {
  Mesh body, cylinder, tube, hemisphere;
  SolidMeshes(int body_sides, int sides, int stacks)
      : body(CylinderMesh(body_sides, true)),
        cylinder(CylinderMesh(sides, true)),
        tube(CylinderMesh(sides, false)),
        hemisphere(HemisphereMesh(sides, stacks)) {}
};

Affine3d PoseTransform(const SegmentPose& pose) {
  return Eigen::Translation3d(pose.position) * pose.orientation.normalized();
}

Affine3d Scaling(double x, double y, double z) { return Affine3d(Eigen::Scaling(x, y, z)); }

// The unit meshes a solid is made of, each with where it goes, handed to `part(mesh, transform)`;
// the radius scaled by `radius_scale` (the ghost is thinner).
void ForEachPart(const SolidMeshes& meshes, const Solid& solid, double radius_scale,
                 const auto& part) {
  const Shape& s = solid.shape;
  const Affine3d pose = PoseTransform(solid.pose);
  const double r = s.radius_m * radius_scale;
  switch (s.kind) {
    case ShapeKind::kBox: {
      static const Mesh cube = CubeMesh();
      part(cube, pose * Scaling(s.box_m.x(), s.box_m.y(), s.box_m.z()));
      break;
    }
    case ShapeKind::kCylinder:
      part(s.radius_m > 0.1 ? meshes.body : meshes.cylinder, pose * Scaling(r, r, s.length_m));
      break;
    case ShapeKind::kCapsule: {
      const double straight = s.length_m - 2.0 * s.radius_m;
      if (straight > 1e-9) part(meshes.tube, pose * Scaling(r, r, straight));
      const double half = 0.5 * std::max(0.0, straight);
      part(meshes.hemisphere, pose * Eigen::Translation3d(0, 0, half) * Scaling(r, r, r));
      // The other end turned over (a rotation: mirroring would turn the faces inside out).
      part(meshes.hemisphere, pose * Eigen::Translation3d(0, 0, -half) *
                                  Eigen::AngleAxisd(kPi, Vector3d::UnitX()) * Scaling(r, r, r));
      break;
    }
  }
}

// A solid into a batch.
void AddSolid(Batch& batch, const SolidMeshes& meshes, const Solid& solid, Rgb colour,
              std::uint8_t alpha = 255, double radius_scale = 1.0) {
  ForEachPart(meshes, solid, radius_scale,
              [&](const Mesh& mesh, const Affine3d& t) { batch.Add(mesh, t, colour, alpha); });
}

/// The plane n·p + d = 0 (n unit) a shadow falls on.
struct Plane {
  Vector3d n = Vector3d::UnitZ();
  double d = 0.0;
};

/// Work space of AddShadow, kept from frame to frame so that it allocates nothing.
struct ShadowScratch {
  std::vector<Vector3d> points;       // on the plane
  std::vector<Eigen::Vector2d> flat;  // the same in the plane's own coordinates
  std::vector<int> order, hull;
};

// A solid's shadow on `plane` along the light `l`: its vertices moved along l onto the plane,
// and their convex hull as a fan of triangles. Every solid is convex, so the hull is exactly the
// flattened solid's outline, in one layer of a few triangles (flattening the whole mesh cost
// ≈ 6 % of a frame's instructions more: llvmpipe pays per triangle).
void AddShadow(Batch& shadow, const SolidMeshes& meshes, const Solid& solid, const Plane& plane,
               const Vector3d& l, ShadowScratch& s) {
  s.points.clear();
  ForEachPart(meshes, solid, 1.0, [&](const Mesh& mesh, const Affine3d& t) {
    for (const Vector3d& v : mesh.position) {
      const Vector3d p = t * v;
      s.points.push_back(p - l * ((plane.n.dot(p) + plane.d) / plane.n.dot(l)));
    }
  });
  // Andrew's monotone chain in the plane's coordinates (u × v = n: counter-clockwise seen from
  // the side n points to).
  const Vector3d u = plane.n.unitOrthogonal(), v = plane.n.cross(u);
  s.flat.clear();
  s.order.clear();
  for (const Vector3d& p : s.points) {
    s.order.push_back(static_cast<int>(s.flat.size()));
    s.flat.emplace_back(u.dot(p), v.dot(p));
  }
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
    return s.flat[a].x() < s.flat[b].x() ||
           (s.flat[a].x() == s.flat[b].x() && s.flat[a].y() < s.flat[b].y());
  });
  const auto turns_left = [&](int a, int b, int c) {
    const Eigen::Vector2d ab = s.flat[b] - s.flat[a], ac = s.flat[c] - s.flat[a];
    return ab.x() * ac.y() - ab.y() * ac.x() > 1e-12;
  };
  s.hull.clear();
  for (int pass = 0; pass < 2; ++pass) {  // the lower chain, then the upper
    const std::size_t start = s.hull.size();
    for (std::size_t k = 0; k < s.order.size(); ++k) {
      const int i = pass == 0 ? s.order[k] : s.order[s.order.size() - 1 - k];
      while (s.hull.size() >= start + 2 &&
             !turns_left(s.hull[s.hull.size() - 2], s.hull.back(), i)) {
        s.hull.pop_back();
      }
      s.hull.push_back(i);
    }
    s.hull.pop_back();  // each chain's last point starts the other
  }
  shadow.AddFan(s.points, s.hull);
}

// The ground's colours fade with the distance from the robot (the patch's centre): the checker
// squares into their mean colour from kFadeStartM to the patch's edge, then that into the
// horizon colour (where it meets the sky) by kHorizonM. Faded by vertex colours, no fog: on
// llvmpipe fog costs per pixel, and the ground is most of the picture.
constexpr double kFadeStartM = 3.5;
constexpr double kHorizonM = 40.0;

Vector3d Mix(Rgb a, Rgb b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  return Vector3d(a.r + t * (b.r - a.r), a.g + t * (b.g - a.g), a.b + t * (b.b - a.b)) / 255.0;
}

Rgb GroundMeanColour() {
  return {static_cast<std::uint8_t>((kGroundLightColour.r + kGroundDarkColour.r) / 2),
          static_cast<std::uint8_t>((kGroundLightColour.g + kGroundDarkColour.g) / 2),
          static_cast<std::uint8_t>((kGroundLightColour.b + kGroundDarkColour.b) / 2)};
}

// A vertex of the near patch in `base` faded toward the mean colour by its distance from the
// centre (square rings: the fade ends exactly at the patch's edge).
void FadedVertex(Rgb base, double x, double y) {
  const double edge = kCheckerHalfCells * kCheckerM;
  const double r = std::max(std::abs(x), std::abs(y));
  const Vector3d c = Mix(base, GroundMeanColour(), (r - kFadeStartM) / (edge - kFadeStartM));
  glColor4d(c.x(), c.y(), c.z(), kShadowableAlpha);
  glVertex3d(x, y, 0.0);
}

// A vertex of the checker patch: the mean colour, and in alpha how much of the checker texture
// shows (all of it up to kFadeStartM from the centre, none at the patch's edge; square rings).
void CheckerVertex(double x, double y) {
  const double edge = kCheckerHalfCells * kCheckerM;
  const double r = std::max(std::abs(x), std::abs(y));
  const Rgb mean = GroundMeanColour();
  const double shown = 1.0 - std::clamp((r - kFadeStartM) / (edge - kFadeStartM), 0.0, 1.0);
  glColor4d(mean.r / 255.0, mean.g / 255.0, mean.b / 255.0, shown);
  glTexCoord2d(x / (2.0 * kCheckerM), y / (2.0 * kCheckerM));
  glVertex3d(x, y, 0.0);
}

// The checker squares around the origin on z = 0 (square (i, j) dark when i + j is odd). Up to
// kFadeStartM they do not fade: there each square is a quad of one colour, drawn flat-shaded
// (llvmpipe then has nothing to interpolate or sample per pixel: a textured quad there took
// ≈ 0.2 ms a frame more). Beyond, in the fading ring, many small squares would cost more per
// triangle than they save per pixel: there the 2×2-texel texture of MakeCheckerTexture repeats
// every two squares on four quads, mixed with the mean colour by the vertex alpha. Within each of
// those quads the distance max(|x|, |y|) is linear, so interpolated alphas fade it exactly.
void EmitCheckerCentre() {  // drawn with GL_FLAT
  const int n = static_cast<int>(std::lround(kFadeStartM / kCheckerM));
  glBegin(GL_QUADS);
  for (int i = -n; i < n; ++i) {
    for (int j = -n; j < n; ++j) {
      Colour((i + j) % 2 != 0 ? kGroundDarkColour : kGroundLightColour, kShadowableAlpha);
      const double x = i * kCheckerM, y = j * kCheckerM;
      glVertex3d(x, y, 0.0);
      glVertex3d(x + kCheckerM, y, 0.0);
      glVertex3d(x + kCheckerM, y + kCheckerM, 0.0);
      glVertex3d(x, y + kCheckerM, 0.0);
    }
  }
  glEnd();
}

// Each side of the ring is cut into one quad per centre square along its inner edge, so that
// both share those vertices: with a T-junction there, an edge pixel could fall between them.
void EmitCheckerRing() {  // texels blended with the mean colour: GL_COMBINE
  const double a = kFadeStartM, b = kCheckerHalfCells * kCheckerM;
  const int cuts = 2 * static_cast<int>(std::lround(kFadeStartM / kCheckerM));
  const Eigen::Vector2d corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  glBegin(GL_QUADS);
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d& p = corners[side];
    const Eigen::Vector2d& q = corners[(side + 1) % 4];
    for (int k = 0; k < cuts; ++k) {
      const Eigen::Vector2d u = p + (q - p) * k / cuts, v = p + (q - p) * (k + 1) / cuts;
      CheckerVertex(a * u.x(), a * u.y());
      CheckerVertex(b * u.x(), b * u.y());
      CheckerVertex(b * v.x(), b * v.y());
      CheckerVertex(a * v.x(), a * v.y());
    }
  }
  glEnd();
}

// The checker's texture, and how it meets the vertex colour: texel·α + mean·(1 − α), with
// kShadowableAlpha as the alpha.
GLuint MakeCheckerTexture() {
  const Rgb l = kGroundLightColour, d = kGroundDarkColour;
  const std::uint8_t texels[] = {l.r, l.g, l.b, d.r, d.g, d.b, d.r, d.g, d.b, l.r, l.g, l.b};
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, 2, 2, 0, GL_RGB, GL_UNSIGNED_BYTE, texels);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
  glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_INTERPOLATE);
  glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE0_RGB, GL_TEXTURE);
  glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, GL_SRC_COLOR);
  glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE1_RGB, GL_PRIMARY_COLOR);
  glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, GL_SRC_COLOR);
  glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE2_RGB, GL_PRIMARY_COLOR);
  glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND2_RGB, GL_SRC_ALPHA);
  glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_REPLACE);
  glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE0_ALPHA, GL_CONSTANT);
  glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_ALPHA, GL_SRC_ALPHA);
  const GLfloat constant[] = {0.0f, 0.0f, 0.0f, kShadowableAlpha};
  glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, constant);
  glBindTexture(GL_TEXTURE_2D, 0);
  return texture;
}

// Lines every metre over the checker squares, fading with them: each line in three pieces
// (fading in, full, fading out), few segments (llvmpipe pays per primitive).
void EmitGridLines() {
  const int metres = static_cast<int>(kCheckerHalfCells * kCheckerM);
  const double stops[] = {-static_cast<double>(metres), -kFadeStartM, kFadeStartM,
                          static_cast<double>(metres)};
  glBegin(GL_LINES);
  for (int k = -metres; k <= metres; ++k) {
    for (int piece = 0; piece < 3; ++piece) {
      const double a = stops[piece], b = stops[piece + 1];
      FadedVertex(kGridColour, k, a);
      FadedVertex(kGridColour, k, b);
      FadedVertex(kGridColour, a, k);
      FadedVertex(kGridColour, b, k);
    }
  }
  glEnd();
}

// Beyond the patch: square rings from its edge to far past the horizon distance, the mean
// colour fading into the horizon's.
void EmitFarGround() {
  const double rings[] = {kCheckerHalfCells * kCheckerM, 12.0, 18.0, 26.0, kHorizonM, 120.0};
  const auto colour = [](double r) {
    const double edge = kCheckerHalfCells * kCheckerM;
    // Smooth: fast at first, as fog would.
    const double t = std::sqrt(std::clamp((r - edge) / (kHorizonM - edge), 0.0, 1.0));
    const Vector3d c = Mix(GroundMeanColour(), kSkyHorizonColour, t);
    glColor4d(c.x(), c.y(), c.z(), kShadowableAlpha);
  };
  glBegin(GL_QUADS);
  for (std::size_t k = 0; k + 1 < std::size(rings); ++k) {
    const double a = rings[k], b = rings[k + 1];
    // Four trapezoids per ring, counter-clockwise seen from above.
    const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int side = 0; side < 4; ++side) {
      const double* p = corners[side];
      const double* q = corners[(side + 1) % 4];
      colour(a);
      glVertex3d(a * p[0], a * p[1], 0.0);
      colour(b);
      glVertex3d(b * p[0], b * p[1], 0.0);
      glVertex3d(b * q[0], b * q[1], 0.0);
      colour(a);
      glVertex3d(a * q[0], a * q[1], 0.0);
    }
  }
  glEnd();
}

double GroundHeight(const Scene& scene, double x, double y) {
  return scene.terrain ? scene.terrain->HeightAt(x, y) : 0.0;
}

// The plane the robot's shadow falls on: the tangent of the ground under the body (flat: z = 0),
// lifted a little above it (a shadow exactly on the ground would fight it in depth).
Plane ShadowPlane(const Scene& scene) {
  const Vector3d& body = scene.robot.body.pose.position;
  constexpr double e = 0.3;
  const auto slope = [&](double dx, double dy) {
    return (GroundHeight(scene, body.x() + dx, body.y() + dy) -
            GroundHeight(scene, body.x() - dx, body.y() - dy)) /
           (2 * e);
  };
  Plane plane;
  plane.n = Vector3d(-slope(e, 0.0), -slope(0.0, e), 1.0).normalized();
  plane.d = -plane.n.dot(Vector3d(body.x(), body.y(), GroundHeight(scene, body.x(), body.y()))) -
            kShadowLiftM;
  return plane;
}

Rgb Scaled(Rgb c, float k) {
  return {static_cast<std::uint8_t>(std::lround(c.r * k)),
          static_cast<std::uint8_t>(std::lround(c.g * k)),
          static_cast<std::uint8_t>(std::lround(c.b * k))};
}

GLuint Compile(const auto& emit) {
  const GLuint list = glGenLists(1);
  glNewList(list, GL_COMPILE);
  emit();
  glEndList();
  return list;
}

/// A piece of terrain in a display list (two levels of detail for height fields) and the
/// sphere that bounds it, for culling.
struct Tile {
  GLuint near_list = 0, far_list = 0;  // the same list when there is one level
  Vector3d centre = Vector3d::Zero();
  double radius = 0.0;
  double draw_radius = kTerrainDrawRadiusM;  // drawn when this close to the robot
};

// Height-field tiles of about 2 m at two levels of detail (llvmpipe pays per triangle): near the
// robot, samples about every 0.25 m, each triangle in the colour of the 0.5 m checker square
// its centre lies in; farther, samples about every 1 m in the squares' mean colour, as the
// ground's squares fade into theirs.
void AddFieldTiles(const HeightGrid& g, std::vector<Tile>& tiles) {
  if (g.nx < 2 || g.ny < 2) return;
  // Sample positions: the grid's own, subdivided where it is coarser than a square (a slope is
  // one 8 m cell wide).
  const int fx = std::max(1, static_cast<int>(std::ceil(g.dx_m / kCheckerM)));
  const int fy = std::max(1, static_cast<int>(std::ceil(g.dy_m / kCheckerM)));
  const int nx = (g.nx - 1) * fx + 1, ny = (g.ny - 1) * fy + 1;
  const double sx = g.dx_m / fx, sy = g.dy_m / fy;
  std::vector<double> z(static_cast<std::size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) z[iy * nx + ix] = g.At(g.x0_m + ix * sx, g.y0_m + iy * sy);
  }
  const auto height = [&](int ix, int iy) {
    return z[std::clamp(iy, 0, ny - 1) * nx + std::clamp(ix, 0, nx - 1)];
  };
  const auto x_of = [&](int ix) { return g.x0_m + ix * sx; };
  const auto y_of = [&](int iy) { return g.y0_m + iy * sy; };
  bool checkered = true;  // while emitting the near level
  const Rgb mean{static_cast<std::uint8_t>((kFieldLightColour.r + kFieldDarkColour.r) / 2),
                 static_cast<std::uint8_t>((kFieldLightColour.g + kFieldDarkColour.g) / 2),
                 static_cast<std::uint8_t>((kFieldLightColour.b + kFieldDarkColour.b) / 2)};
  const auto square_colour = [&](double x, double y) {
    const auto i = static_cast<long>(std::floor(x / kCheckerM));
    const auto j = static_cast<long>(std::floor(y / kCheckerM));
    Colour(!checkered           ? mean
           : ((i + j) & 1) != 0 ? kFieldDarkColour
                                : kFieldLightColour,
           kShadowableAlpha);
  };
  // Cells of `kx` × `ky` samples over [tx, ex) × [ty, ey), two triangles each, split along the
  // diagonal ODE uses; normals from the neighbouring samples.
  const auto emit = [&](int tx, int ty, int ex, int ey, int kx, int ky) {
    const auto vertex = [&](int ix, int iy) {
      ix = std::min(ix, nx - 1);
      iy = std::min(iy, ny - 1);
      const Vector3d n = Vector3d(-(height(ix + kx, iy) - height(ix - kx, iy)) / (2 * kx * sx),
                                  -(height(ix, iy + ky) - height(ix, iy - ky)) / (2 * ky * sy), 1.0)
                             .normalized();
      glNormal3d(n.x(), n.y(), n.z());
      glVertex3d(x_of(ix), y_of(iy), height(ix, iy));
    };
    glBegin(GL_TRIANGLES);
    for (int iy = ty; iy < ey; iy += ky) {
      for (int ix = tx; ix < ex; ix += kx) {
        const double x = x_of(ix), y = y_of(iy);
        const double w = x_of(std::min(ix + kx, nx - 1)) - x;
        const double h = y_of(std::min(iy + ky, ny - 1)) - y;
        square_colour(x + 0.67 * w, y + 0.33 * h);
        vertex(ix, iy);
        vertex(ix + kx, iy);
        vertex(ix + kx, iy + ky);
        square_colour(x + 0.33 * w, y + 0.67 * h);
        vertex(ix, iy);
        vertex(ix + kx, iy + ky);
        vertex(ix, iy + ky);
      }
    }
    glEnd();
  };
  const auto stride = [](double spacing, double want) {
    return std::max(1, static_cast<int>(std::floor(want / spacing + 1e-9)));
  };
  const int near_kx = stride(sx, 0.25), near_ky = stride(sy, 0.25);
  const int far_kx = stride(sx, 1.0), far_ky = stride(sy, 1.0);
  // A tile spans a whole number of far cells (so both levels meet at its edges) of about 2 m.
  const int tile_x = far_kx * std::max(1, static_cast<int>(std::lround(2.0 / (far_kx * sx))));
  const int tile_y = far_ky * std::max(1, static_cast<int>(std::lround(2.0 / (far_ky * sy))));
  for (int ty = 0; ty < ny - 1; ty += tile_y) {
    for (int tx = 0; tx < nx - 1; tx += tile_x) {
      const int ex = std::min(tx + tile_x, nx - 1), ey = std::min(ty + tile_y, ny - 1);
      Tile tile;
      checkered = true;
      tile.near_list = Compile([&] { emit(tx, ty, ex, ey, near_kx, near_ky); });
      checkered = false;
      tile.far_list = Compile([&] { emit(tx, ty, ex, ey, far_kx, far_ky); });
      double lo = height(tx, ty), hi = lo;
      for (int iy = ty; iy <= ey; ++iy) {
        for (int ix = tx; ix <= ex; ++ix) {
          lo = std::min(lo, height(ix, iy));
          hi = std::max(hi, height(ix, iy));
        }
      }
      const Vector3d a(x_of(tx), y_of(ty), lo), b(x_of(ex), y_of(ey), hi);
      tile.centre = 0.5 * (a + b);
      tile.radius = 0.5 * (b - a).norm();
      tiles.push_back(tile);
    }
  }
}

// Terrain boxes grouped into square tiles, each one display list.
void AddBoxTiles(const std::vector<TerrainBox>& boxes, std::vector<Tile>& tiles) {
  std::map<std::pair<long, long>, std::vector<const TerrainBox*>> groups;
  for (const TerrainBox& b : boxes) {
    groups[{std::lround(std::floor(b.x_m / kBoxTileM)), std::lround(std::floor(b.y_m / kBoxTileM))}]
        .push_back(&b);
  }
  const Mesh cube = CubeMesh();
  for (const auto& [key, group] : groups) {
    Vector3d lo = Vector3d::Constant(1e9), hi = Vector3d::Constant(-1e9);
    Tile tile;
    tile.draw_radius = kBoxDrawRadiusM;
    tile.near_list = tile.far_list = Compile([&] {
      Colour(kTerrainColour, kShadowableAlpha);
      glBegin(GL_TRIANGLES);
      for (const TerrainBox* b : group) {
        const Affine3d t = Eigen::Translation3d(b->x_m, b->y_m, 0.5 * b->height_m) *
                           Eigen::AngleAxisd(b->yaw_rad, Vector3d::UnitZ()) *
                           Scaling(b->size_m, b->size_m, b->height_m);
        // Not the bottom face (the last two triangles): it never shows.
        for (std::size_t k = 0; k + 6 < cube.index.size(); ++k) {
          const GLuint i = cube.index[k];
          const Vector3d p = t * cube.position[i];
          // Turned and stretched along its own axes: a face's normal only turns.
          const Vector3d n = t.rotation() * cube.normal[i];
          glNormal3d(n.x(), n.y(), n.z());
          glVertex3d(p.x(), p.y(), p.z());
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
      }
      glEnd();
    });
    tile.centre = 0.5 * (lo + hi);
    tile.radius = 0.5 * (hi - lo).norm();
    tiles.push_back(tile);
  }
}

}  // namespace

void PreferSingleThreadedRasteriser() { setenv("LP_NUM_THREADS", "0", 0); }

struct OsMesaRenderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> pixels;
  FrameSize bound_size{0, 0};
  bool gl_ready = false;

  // Unit meshes: for the robot one set per level of detail (a hemisphere's quarter circle in a
  // quarter of its sides), coarse ones for its shadow (flattened, it shows only outlines).
  const std::vector<SolidMeshes> levels = [] {
    std::vector<SolidMeshes> out;
    for (const int sides : kSideLevels) out.emplace_back(sides, sides, std::max(1, sides / 4));
    return out;
  }();
  const SolidMeshes coarse{24, 6, 1};
  const Mesh cone = ConeMesh(kArrowSides);
  // This frame's view: a point's distance ahead of the eye (for the levels of detail and the
  // depth slice), and the pixels a metre spans at a distance of one metre.
  Eigen::RowVector4d ahead_of_eye = Eigen::RowVector4d::Zero();
  double pixels_per_m_at_1m = 0.0;
  // This frame's batches, one draw call each.
  Batch robot, glowing_feet, arrows, shadow, ghost;
  ShadowScratch shadow_scratch;

  GLuint checker_centre = 0, checker_ring = 0, grid_lines = 0, far_ground = 0, checker_texture = 0;

  // Terrain meshes for the last few terrains drawn: a render thread may draw the sessions of
  // several terrains in turn, and building a height field costs tens of ms.
  struct TerrainMeshes {
    TerrainSpec spec;
    std::vector<Tile> tiles;
    std::uint64_t last_used = 0;  // frame number
  };
  static constexpr std::size_t kTerrainCacheSize = 8;
  std::vector<TerrainMeshes> terrains;
  std::uint64_t frame_number = 0;

  // This frame's eye and where its fog starts.
  Vector3d eye = Vector3d::Zero();
  double fog_start_m = 0.0;

  // Frames on flat ground share one clear of the depth buffer among kDepthSlices (see
  // BeginFrame).
  static constexpr int kDepthSlices = 255;
  int depth_slice = 0;  // the last frame's; 0: clear before the next one
  std::uint64_t depth_clears = 0;

  // Destroying the context frees its display lists (they are shared with no other context).
  ~Impl() {
    if (context != nullptr) OSMesaDestroyContext(context);
  }

  // --- setup ----------------------------------------------------------------------------------

  void Bind(FrameSize size) {
    if (size == bound_size && OSMesaGetCurrentContext() == context) return;
    pixels.resize(static_cast<std::size_t>(size.width) * size.height * 4);
    if (!OSMesaMakeCurrent(context, pixels.data(), GL_UNSIGNED_BYTE, size.width, size.height)) {
      throw std::runtime_error("OSMesaMakeCurrent failed for " + FormatFrameSize(size));
    }
    bound_size = size;
    depth_slice = 0;  // a new buffer: its depths undefined
    if (!gl_ready) InitGl();
  }

  void InitGl() {
    checker_texture = MakeCheckerTexture();
    checker_centre = Compile([] { EmitCheckerCentre(); });
    checker_ring = Compile([] { EmitCheckerRing(); });
    grid_lines = Compile([] { EmitGridLines(); });
    far_ground = Compile([] { EmitFarGround(); });

    // Every normal is unit (meshes transformed on the CPU): no GL_NORMALIZE.
    glShadeModel(GL_SMOOTH);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    const GLfloat none[] = {0.0f, 0.0f, 0.0f, 1.0f};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, none);
    const GLfloat key_ambient[] = {kKeyAmbient, kKeyAmbient, kKeyAmbient, 1.0f};
    const GLfloat key_diffuse[] = {kKeyDiffuse, kKeyDiffuse, kKeyDiffuse, 1.0f};
    const GLfloat fill_diffuse[] = {kFillDiffuse, kFillDiffuse, kFillDiffuse, 1.0f};
    glLightfv(GL_LIGHT0, GL_AMBIENT, key_ambient);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, none);
    glLightfv(GL_LIGHT1, GL_AMBIENT, none);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, none);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHT1);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, none);

    const GLfloat fog[] = {kSkyHorizonColour.r / 255.0f, kSkyHorizonColour.g / 255.0f,
                           kSkyHorizonColour.b / 255.0f, 1.0f};
    glFogi(GL_FOG_MODE, GL_LINEAR);
    glFogfv(GL_FOG_COLOR, fog);
    glClearColor(fog[0], fog[1], fog[2], 1.0f);
    glClearStencil(0);
    gl_ready = true;
  }

  // --- the world ------------------------------------------------------------------------------

  // Above the horizon, a gradient up to the top colour (below it the clear colour, the horizon
  // colour, meets the fogged ground). Drawn only where it shows: every pixel costs.
  static void DrawSky(const CameraView& view, FrameSize size) {
    Vector3d ahead = view.target - view.eye;
    ahead.z() = 0.0;
    if (ahead.norm() < 1e-6) return;  // looking straight down: no sky in view
    const auto p = ProjectToPixel(view, size, view.eye + 1e4 * ahead.normalized());
    if (!p) return;
    const double horizon = 1.0 - 2.0 * p->y() / size.height;  // normalised device y
    if (horizon >= 1.0) return;
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_DEPTH_TEST);
    glBegin(GL_QUADS);
    Colour(kSkyHorizonColour);
    glVertex2d(-1.0, std::max(horizon, -1.0));
    glVertex2d(1.0, std::max(horizon, -1.0));
    Colour(kSkyTopColour);
    glVertex2d(1.0, 1.0);
    glVertex2d(-1.0, 1.0);
    glEnd();
    glEnable(GL_DEPTH_TEST);
  }

  static void SetLights() {
    // Positions are transformed by the modelview in force now, the view: world directions.
    const GLfloat key[] = {static_cast<GLfloat>(kKeyLight.x()), static_cast<GLfloat>(kKeyLight.y()),
                           static_cast<GLfloat>(kKeyLight.z()), 0.0f};
    const GLfloat fill[] = {static_cast<GLfloat>(kFillLight.x()),
                            static_cast<GLfloat>(kFillLight.y()),
                            static_cast<GLfloat>(kFillLight.z()), 0.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, key);
    glLightfv(GL_LIGHT1, GL_POSITION, fill);
  }

  // The ground around the robot (shifted by whole metres, so the squares stay put): checker
  // squares fading out, the far ground fading into the horizon, the metre lines. Unlit: facing
  // straight up, the ground's lighting is exactly 1. `depth_tested`: drawn with the depth test
  // on (else in the order given, over what is there).
  void DrawGround(const Scene& scene, const Vector3d& centre, bool depth_tested) const {
    const double z = scene.terrain ? scene.terrain->plane_z_m : 0.0;
    glDisable(GL_LIGHTING);
    glPushMatrix();
    glTranslated(std::floor(centre.x()), std::floor(centre.y()), z);
    // Pushed back a little so that lines, shadows and the trail drawn on it always win.
    if (depth_tested) {
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1.0f, 1.0f);
    }
    glShadeModel(GL_FLAT);
    glCallList(checker_centre);
    glShadeModel(GL_SMOOTH);
    glBindTexture(GL_TEXTURE_2D, checker_texture);
    glEnable(GL_TEXTURE_2D);
    glCallList(checker_ring);
    glDisable(GL_TEXTURE_2D);
    glCallList(far_ground);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glCallList(grid_lines);
    glPopMatrix();
    glEnable(GL_LIGHTING);
  }

  // The tiles of a terrain (height field and boxes), built on first use and kept while the
  // terrain is among the last few drawn.
  const std::vector<Tile>& TerrainTiles(const TerrainGeometry& terrain) {
    for (TerrainMeshes& t : terrains) {
      if (t.spec == terrain.spec) {
        t.last_used = frame_number;
        return t.tiles;
      }
    }
    if (terrains.size() == kTerrainCacheSize) {
      const auto oldest = std::min_element(
          terrains.begin(), terrains.end(),
          [](const TerrainMeshes& a, const TerrainMeshes& b) { return a.last_used < b.last_used; });
      for (const Tile& t : oldest->tiles) {
        glDeleteLists(t.near_list, 1);
        if (t.far_list != t.near_list) glDeleteLists(t.far_list, 1);
      }
      terrains.erase(oldest);
    }
    TerrainMeshes meshes{terrain.spec, {}, frame_number};
    AddFieldTiles(terrain.grid, meshes.tiles);
    AddBoxTiles(terrain.boxes, meshes.tiles);
    terrains.push_back(std::move(meshes));
    return terrains.back().tiles;
  }

  // Whether any of a sphere lies beyond the fog's start.
  bool NeedsFog(const Vector3d& centre, double radius) const {
    return (centre - eye).norm() + radius > fog_start_m;
  }

  // The terrain's tiles near enough and inside the view (bounding spheres against the
  // frustum's side planes), those wholly nearer than the fog's start without fog.
  void DrawTerrain(const Scene& scene, const Vector3d& centre,
                   const Eigen::Matrix4d& view_projection) {
    if (!scene.terrain) return;
    const std::vector<Tile>& tiles = TerrainTiles(*scene.terrain);
    if (tiles.empty()) return;
    // The side planes from the rows of the matrix (Gribb–Hartmann).
    std::array<Eigen::Vector4d, 4> planes;
    for (int k = 0; k < 2; ++k) {
      planes[2 * k] = view_projection.row(3).transpose() + view_projection.row(k).transpose();
      planes[2 * k + 1] = view_projection.row(3).transpose() - view_projection.row(k).transpose();
    }
    for (auto& p : planes) p /= p.head<3>().norm();
    const Vector3d flat_centre(centre.x(), centre.y(), 0.0);
    glEnable(GL_POLYGON_OFFSET_FILL);  // as the ground: the shadow and trail lie on it
    glPolygonOffset(1.0f, 1.0f);
    glEnable(GL_CULL_FACE);
    for (const bool fogged : {false, true}) {
      if (fogged) glEnable(GL_FOG);
      for (const Tile& t : tiles) {
        const Vector3d flat(t.centre.x(), t.centre.y(), 0.0);
        const double distance = (flat - flat_centre).norm() - t.radius;
        if (distance > t.draw_radius || fogged != NeedsFog(t.centre, t.radius)) continue;
        bool visible = true;
        for (const auto& p : planes) {
          visible = visible && p.head<3>().dot(t.centre) + p.w() > -t.radius;
        }
        if (visible) glCallList(distance < kFieldNearM ? t.near_list : t.far_list);
      }
      glDisable(GL_FOG);
    }
    glDisable(GL_CULL_FACE);
    glDisable(GL_POLYGON_OFFSET_FILL);
  }

  static void DrawTrail(const Scene& scene) {
    if (scene.trail.empty()) return;
    glDisable(GL_LIGHTING);
    glLineWidth(kTrailWidthPx);
    Colour(kTrailColour, kShadowableAlpha);
    glBegin(GL_LINE_STRIP);
    const auto point = [&](const Vector3d& p) {
      glVertex3d(p.x(), p.y(), GroundHeight(scene, p.x(), p.y()) + kTrailLiftM);
    };
    for (const Vector3d& p : scene.trail) point(p);
    point(scene.robot.body.pose.position);  // up to where the robot is now
    glEnd();
    glLineWidth(1.0f);
    glEnable(GL_LIGHTING);
  }

  // --- the robot ------------------------------------------------------------------------------

  // The meshes for a round part of `radius_m` centred at `centre`, in this frame's view.
  const SolidMeshes& Level(const Vector3d& centre, double radius_m) const {
    const double distance = ahead_of_eye.dot(centre.homogeneous());
    if (!(distance > kNearM)) return levels.back();
    const double radius_px = radius_m * pixels_per_m_at_1m / distance;
    for (std::size_t k = 0; k < levels.size(); ++k) {
      if (radius_px * (1.0 - std::cos(kPi / kSideLevels[k])) <= kFacetErrorPx) return levels[k];
    }
    return levels.back();
  }
  const SolidMeshes& Level(const Solid& solid, double radius_scale = 1.0) const {
    return Level(solid.pose.position, radius_scale * solid.shape.radius_m);
  }

  // This frame's batches: the robot, its lit feet, its force arrows, its shadow and its ghost.
  void BuildBatches(const Scene& scene, const Eigen::Matrix4d& view_matrix,
                    const Eigen::Matrix4d& projection, FrameSize size) {
    ahead_of_eye = -view_matrix.row(2);
    pixels_per_m_at_1m = 0.5 * size.height * projection(1, 1);  // 1 / tan(fov / 2)
    for (Batch* b : {&robot, &glowing_feet, &arrows, &shadow, &ghost}) b->Clear();
    const Plane plane = ShadowPlane(scene);
    AddSolid(robot, Level(scene.robot.body), scene.robot.body, kBodyColour);
    AddShadow(shadow, coarse, scene.robot.body, plane, kKeyLight, shadow_scratch);
    for (int j = 0; j < kJointCount; ++j) {
      const Solid& segment = scene.robot.segments[j];
      AddSolid(robot, Level(segment), segment, ColourOf(scene.controller[j]));
      AddShadow(shadow, coarse, scene.robot.segments[j], plane, kKeyLight, shadow_scratch);
    }
    for (int leg = 0; leg < kLegCount; ++leg) {
      // A ball on the centre of the tibia's rounded end.
      const Solid& tibia = scene.robot.segments[JointIndex(leg, JointKind::kKnee)];
      const double along = 0.5 * tibia.shape.length_m - tibia.shape.radius_m;
      const Vector3d c = tibia.pose.position + tibia.pose.orientation * Vector3d(0, 0, along);
      const double r = kFootRadiusScale * tibia.shape.radius_m;
      // A foot on the ground glows: part of its colour is emitted (see DrawRobot).
      const bool on = scene.feet[leg].contact;
      Batch& batch = on ? glowing_feet : robot;
      const Rgb colour = on ? Scaled(kFootContactColour, 1.0f - kFootGlow) : kFootColour;
      const Affine3d at = Eigen::Translation3d(c) * Scaling(r, r, r);
      const Mesh& ball = Level(c, r).hemisphere;
      batch.Add(ball, at, colour);
      batch.Add(ball, at * Eigen::AngleAxisd(kPi, Vector3d::UnitX()), colour);
    }
    for (const SceneFoot& foot : scene.feet) {
      const double f = foot.force_n.norm();
      if (!(f >= kForceMinNewton)) continue;  // also skips NaN
      const double length = std::min(kForceMaxLengthM, kForceMetresPerNewton * f);
      const double head = std::min(0.05, 0.4 * length);
      const Affine3d base = Eigen::Translation3d(foot.position_m) *
                            Quaterniond::FromTwoVectors(Vector3d::UnitZ(), foot.force_n);
      arrows.Add(coarse.cylinder,
                 base * Eigen::Translation3d(0, 0, 0.5 * (length - head)) *
                     Scaling(kArrowShaftRadiusM, kArrowShaftRadiusM, length - head),
                 kForceColour);
      arrows.Add(cone,
                 base * Eigen::Translation3d(0, 0, length - head) *
                     Scaling(kArrowHeadRadiusM, kArrowHeadRadiusM, head),
                 kForceColour);
    }
    if (scene.ghost) {
      const auto alpha = static_cast<std::uint8_t>(std::lround(255 * kGhostAlpha));
      for (const Solid& s : scene.ghost->segments) {
        AddSolid(ghost, Level(s, kGhostRadiusScale), s, kGhostColour, alpha, kGhostRadiusScale);
      }
    }
  }

  void DrawRobot() const {
    robot.Draw(true);
    if (!glowing_feet.empty()) {
      // Emitted 0.4 of the colour plus 0.6 lit: the top shows exactly the palette colour, the
      // shaded side stays bright.
      const GLfloat glow[] = {kFootGlow * kFootContactColour.r / 255.0f,
                              kFootGlow * kFootContactColour.g / 255.0f,
                              kFootGlow * kFootContactColour.b / 255.0f, 1.0f};
      const GLfloat none[] = {0.0f, 0.0f, 0.0f, 1.0f};
      glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, glow);
      glowing_feet.Draw(true);
      glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, none);
    }
    arrows.Draw(true);
  }

  // The robot's shadow (built flat on the ground in BuildBatches), each pixel darkened once
  // although the outlines of neighbouring parts overlap: the colour is multiplied by the alpha
  // already there, and the alpha set to 1. What the shadow may darken was drawn with
  // kShadowableAlpha; all else, and what it has darkened, has alpha 1 and stays as it is. (A
  // stencil did the same at ≈ 5 % of a frame more: llvmpipe then reads and writes the depth and
  // stencil buffer at every pixel of the shadow.)
  void DrawShadow() const {
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_ZERO, GL_DST_ALPHA, GL_ONE, GL_ZERO);
    glDepthMask(GL_FALSE);
    glColor4f(0.0f, 0.0f, 0.0f, 1.0f);
    shadow.Draw(false);
    glDepthMask(GL_TRUE);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
  }

  // The parts of the arrows hidden inside a leg or behind the body, faintly; then the ghost.
  void DrawTranslucent() const {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glEnable(GL_CULL_FACE);
    if (!arrows.empty()) {
      glDepthFunc(GL_GREATER);
      glDisable(GL_LIGHTING);
      Colour(kForceColour, 0.45f);
      arrows.Draw(false);
      glEnable(GL_LIGHTING);
      glDepthFunc(GL_LESS);
    }
    ghost.Draw(true);  // its alpha is in its colours
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }

  // The nearest and farthest distances from the eye, along its axis, of what is drawn depth-tested
  // over flat ground (robot, arrows, ghost); nullopt if nothing is.
  std::optional<std::pair<double, double>> DepthExtent() const {
    double nearest = std::numeric_limits<double>::infinity(), farthest = -nearest;
    for (const Batch* b : {&robot, &glowing_feet, &arrows, &ghost}) {
      for (std::size_t i = 0; i + 2 < b->position.size(); i += 3) {
        const double d = ahead_of_eye.dot(
            Eigen::Vector4d(b->position[i], b->position[i + 1], b->position[i + 2], 1.0));
        nearest = std::min(nearest, d);
        farthest = std::max(farthest, d);
      }
    }
    if (!(nearest <= farthest)) return std::nullopt;
    return std::pair(nearest, farthest);
  }

  // Clears the frame. Over flat ground only the robot's pixels need depths, yet clearing the
  // depth buffer reads and writes every pixel; so those frames clear it once every kDepthSlices
  // frames: the k-th frame after a clear draws its robot into the k-th slice of the depth range
  // counted from the far end, in front of every earlier frame's depths (UseDepthSlice).
  void BeginFrame(bool flat) {
    GLbitfield clear = GL_COLOR_BUFFER_BIT;
    if (flat && depth_slice > 0 && depth_slice < kDepthSlices) {
      ++depth_slice;
    } else {
      depth_slice = flat ? 1 : 0;
      clear |= GL_DEPTH_BUFFER_BIT;
      ++depth_clears;
    }
    glClear(clear);
  }

  // Depth-tests what follows (robot, arrows, ghost) within this frame's slice (see above), between
  // clipping planes just around it: the same pixels, depths as fine as with the whole range.
  void UseDepthSlice(const CameraView& view, FrameSize size) {
    const double slice = 1.0 / (kDepthSlices + 1);
    glDepthRange(1.0 - depth_slice * slice, 1.0 - (depth_slice - 1) * slice);
    const auto extent = DepthExtent();
    if (!extent) return;
    constexpr double kMarginM = 0.05;
    const double near_m = std::max(kNearM, extent->first - kMarginM);
    const double far_m = std::min(kFarM, extent->second + kMarginM);
    if (!(near_m < far_m)) return;  // all of it beyond the far plane: nothing shows
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(ProjectionMatrix(view, size, near_m, far_m).data());
    glMatrixMode(GL_MODELVIEW);
  }

  ImageView Render(const Scene& scene, const Camera& camera, FrameSize size) {
    ValidateFrameSize(size);
    camera.Validate();
    Bind(size);
    ++frame_number;
    const CameraView view = ViewOf(camera, scene.robot.body.pose);
    const Eigen::Matrix4d projection = ProjectionMatrix(view, size);
    const Eigen::Matrix4d view_matrix = ViewMatrix(view);
    BuildBatches(scene, view_matrix, projection, size);

    glViewport(0, 0, size.width, size.height);
    glDepthRange(0.0, 1.0);
    // Flat ground seen from above, the usual view: see below.
    const bool flat = !scene.terrain && view.eye.z() > 0.0;
    BeginFrame(flat);
    DrawSky(view, size);

    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(projection.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(view_matrix.data());
    SetLights();
    glEnable(GL_LIGHTING);
    // The terrain's fog starts beyond the farthest near square (up to √2·6 m from the target).
    eye = view.eye;
    fog_start_m = (view.eye - view.target).norm() + std::sqrt(2.0) * kCheckerHalfCells * kCheckerM +
                  kFogMarginM;
    glFogf(GL_FOG_START, static_cast<float>(fog_start_m));
    glFogf(GL_FOG_END, static_cast<float>(fog_start_m + kFogDepthM));

    if (flat) {
      // Flat ground seen from above: the ground and what lies on it (trail, shadow) hide
      // nothing, so they go first without the depth test (llvmpipe then leaves the depth buffer
      // alone for most of the picture: ≈ 7 % of a frame), and the robot over them, depth-tested
      // against itself only. A foot sunk a few millimetres shows through.
      glDisable(GL_DEPTH_TEST);
      DrawGround(scene, view.target, false);
      DrawTrail(scene);
      DrawShadow();
      glEnable(GL_DEPTH_TEST);
      UseDepthSlice(view, size);
      glEnable(GL_CULL_FACE);
      DrawRobot();
      glDisable(GL_CULL_FACE);
    } else {
      // Terrain, or an eye under the ground: opaque parts nearest first (the robot, the terrain,
      // then the ground under both), so that hidden pixels fail the depth test before they are
      // shaded; then what lies on the ground (trail, shadow).
      glEnable(GL_CULL_FACE);
      DrawRobot();
      glDisable(GL_CULL_FACE);
      DrawTerrain(scene, view.target, projection * view_matrix);
      DrawGround(scene, view.target, true);
      DrawTrail(scene);
      DrawShadow();
    }
    DrawTranslucent();
    glDisable(GL_LIGHTING);

    glFinish();  // OSMesa's buffer is complete only once the pipeline has drained
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
      char text[64];
      std::snprintf(text, sizeof text, "OpenGL error 0x%04x while rendering", error);
      throw std::runtime_error(text);
    }
    return {pixels.data(), size.width, size.height, true};
  }
};

OsMesaRenderer::OsMesaRenderer() : impl_(std::make_unique<Impl>()) {
  // RGBA (the alpha marks what the shadow may darken), 24-bit depth, no stencil or accumulation.
  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (impl_->context == nullptr) throw std::runtime_error("OSMesaCreateContextExt failed");
}

OsMesaRenderer::~OsMesaRenderer() = default;

std::uint64_t OsMesaRenderer::depth_clears() const { return impl_->depth_clears; }

ImageView OsMesaRenderer::Render(const Scene& scene, const Camera& camera, FrameSize size) {
  return impl_->Render(scene, camera, size);
}

}  // namespace hexapod::render
