#pragma once
// The ground a run walks on: a pure description (TerrainSpec) and its pure, seeded generation
// (boxes, height samples). No ODE types: HexapodWorld turns the generated geometry into geoms.

#include <cstdint>
#include <string_view>
#include <vector>

namespace hexapod {

enum class TerrainKind {
  kFlat,         ///< the ground plane z = 0
  kBoxes,        ///< random boxes standing on the plane
  kHeightField,  ///< smooth random bumps
  kSlope,        ///< a ramp uphill toward +Y (downhill when negative)
};
std::string_view TerrainKindName(TerrainKind kind);

/// Where terrain lies (m). The robot starts at the origin and walks toward +Y.
struct TerrainArea {
  double x_min = -4.0, x_max = 4.0;
  double y_min = -2.0, y_max = 20.0;
};
inline constexpr TerrainArea kTerrainArea{};
/// Within this distance of the origin (for slopes: for y below it) the ground is exactly z = 0,
/// so the robot starts standing on flat ground as on the plain plane.
/// The standing robot's feet reach 0.98 m from its centre.
inline constexpr double kStartZoneRadiusM = 1.2;
/// Beyond the start zone, heights (slopes: the gradient) ramp in smoothly over this distance.
inline constexpr double kStartRampM = 1.0;

/// A terrain: kind and parameters. Plain data; the same spec always generates the same terrain.
struct TerrainSpec {
  TerrainKind kind = TerrainKind::kFlat;
  double height_m = 0.03;       ///< boxes, heightfield: tallest point (m), in (0, 1]
  std::uint32_t seed = 1;       ///< boxes, heightfield: seeds the generator
  double density_per_m2 = 2.0;  ///< boxes: box count per m² of the terrain area, in (0, 50]
  double box_size_m = 0.2;      ///< boxes: side of each square box, in [0.02, 2]
  double cell_m = 0.25;         ///< heightfield: spacing of the random control heights, [0.1, 10]
  double slope_deg = 5.0;       ///< slope: uphill toward +Y (negative: downhill), |deg| <= 30

  /// Throws std::invalid_argument naming the bad parameter and its value (only the parameters
  /// of `kind` are checked).
  void Validate() const;
  bool operator==(const TerrainSpec&) const = default;
};

/// A box standing on z = 0 with a square footprint, turned by yaw about +Z.
struct TerrainBox {
  double x_m = 0.0, y_m = 0.0;  ///< footprint centre
  double size_m = 0.2;          ///< footprint side
  double yaw_rad = 0.0;
  double height_m = 0.0;  ///< its top face
  /// Whether (x, y) lies on the footprint, shrunk by `margin_m` on every side.
  bool Covers(double x, double y, double margin_m = 0.0) const;
  /// Distance from (x, y) to the footprint (0 on it).
  double DistanceTo(double x, double y) const;
};

/// Heights on a regular grid, z[iy * nx + ix] at (x0 + ix·dx, y0 + iy·dy). Between samples the
/// surface is two flat triangles per cell, split along the diagonal from (ix, iy) to
/// (ix + 1, iy + 1): exactly what ODE's heightfield collides with.
struct HeightGrid {
  double x0_m = 0.0, y0_m = 0.0;
  double dx_m = 0.1, dy_m = 0.1;
  int nx = 0, ny = 0;
  std::vector<double> z_m;

  double Width() const { return (nx - 1) * dx_m; }  ///< extent along X
  double Depth() const { return (ny - 1) * dy_m; }  ///< extent along Y
  bool Contains(double x, double y) const;
  /// The surface height at (x, y); the nearest edge sample's height outside the grid.
  double At(double x, double y) const;
};

/// Seeded boxes over kTerrainArea, none reaching into the start zone; their heights are
/// uniform in (0, height_m], scaled down smoothly near the start zone.
std::vector<TerrainBox> GenerateBoxes(const TerrainSpec& spec);
/// The height samples of a heightfield (smooth value noise in [0, height_m], zero in the start
/// zone) or of a slope (a profile along Y); an empty grid for the other kinds.
HeightGrid GenerateHeightGrid(const TerrainSpec& spec);

/// Everything a world builds from one spec, and the height of the ground anywhere.
struct TerrainGeometry {
  TerrainSpec spec;
  std::vector<TerrainBox> boxes;  ///< kBoxes
  HeightGrid grid;                ///< kHeightField, kSlope
  /// Height of a fallback plane under everything (kHeightField, kSlope: just below the lowest
  /// sample, so it only catches a robot that walks off the grid; otherwise 0).
  double plane_z_m = 0.0;

  /// What a foot standing at (x, y) rests on (m).
  double HeightAt(double x, double y) const;
};

/// Validates the spec and generates its geometry. Pure: same spec → same geometry.
TerrainGeometry GenerateTerrain(const TerrainSpec& spec);

}  // namespace hexapod
