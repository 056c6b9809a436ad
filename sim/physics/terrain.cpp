#include "sim/physics/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace hexapod {
namespace {

// Uniform numbers from the standard-specified mt19937_64 with our own conversion (the standard
// library's distributions differ between implementations): the same seed gives the same terrain
// with any compiler.
class Uniform {
 public:
  Uniform(std::uint32_t seed, std::uint64_t salt)
      : engine_(static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ULL ^ salt) {}
  /// [0, 1)
  double Next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

constexpr std::uint64_t kBoxSalt = 0xB0B0B0B0ULL;
constexpr std::uint64_t kFieldSalt = 0xF1E1D000ULL;

double SmoothStep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// 0 up to `start`, rising smoothly to 1 over kStartRampM.
double Ramp(double distance, double start) { return SmoothStep((distance - start) / kStartRampM); }

// The slope profile: flat up to the start zone, then the gradient grows linearly over the ramp
// (a parabola, so the surface has no kink), then a straight incline.
double SlopeProfile(double slope_deg, double y) {
  const double g = std::tan(slope_deg * std::numbers::pi / 180.0);
  const double s = y - kStartZoneRadiusM;
  if (s <= 1e-9) return 0.0;  // a sample row on the zone's edge stays exactly flat
  if (s < kStartRampM) return g * s * s / (2.0 * kStartRampM);
  return g * (s - 0.5 * kStartRampM);
}

int SampleCount(double extent, double spacing) {
  return static_cast<int>(std::ceil(extent / spacing - 1e-9)) + 1;
}

void Check(bool ok, const char* kind, const char* name, double value, const char* rule) {
  if (!ok) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", value);
    throw std::invalid_argument(std::string(kind) + " " + name + " must be " + rule + ", got " +
                                got);
  }
}

}  // namespace

std::string_view TerrainKindName(TerrainKind kind) {
  switch (kind) {
    case TerrainKind::kFlat:
      return "flat";
    case TerrainKind::kBoxes:
      return "boxes";
    case TerrainKind::kHeightField:
      return "heightfield";
    case TerrainKind::kSlope:
      return "slope";
  }
  return "?";
}

void TerrainSpec::Validate() const {
  switch (kind) {
    case TerrainKind::kFlat:
      return;
    case TerrainKind::kBoxes:
      Check(height_m > 0.0 && height_m <= 1.0, "boxes", "height", height_m, "in (0, 1] m");
      Check(density_per_m2 > 0.0 && density_per_m2 <= 50.0, "boxes", "density", density_per_m2,
            "in (0, 50] boxes per m^2");
      Check(box_size_m >= 0.02 && box_size_m <= 2.0, "boxes", "size", box_size_m, "in [0.02, 2] m");
      return;
    case TerrainKind::kHeightField:
      Check(height_m > 0.0 && height_m <= 1.0, "heightfield", "height", height_m, "in (0, 1] m");
      Check(cell_m >= 0.1 && cell_m <= 10.0, "heightfield", "cell", cell_m, "in [0.1, 10] m");
      return;
    case TerrainKind::kSlope:
      Check(std::abs(slope_deg) <= 30.0, "slope", "deg", slope_deg, "in [-30, 30] degrees");
      return;
  }
  throw std::invalid_argument("unknown terrain kind");
}

bool TerrainBox::Covers(double x, double y, double margin_m) const {
  // Into the box frame: rotate the offset by -yaw.
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double dx = x - x_m, dy = y - y_m;
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  const double half = 0.5 * size_m - margin_m;
  return std::abs(u) <= half && std::abs(v) <= half;
}

double TerrainBox::DistanceTo(double x, double y) const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double dx = x - x_m, dy = y - y_m;
  const double half = 0.5 * size_m;
  const double u = std::max(std::abs(c * dx + s * dy) - half, 0.0);
  const double v = std::max(std::abs(-s * dx + c * dy) - half, 0.0);
  return std::hypot(u, v);
}

bool HeightGrid::Contains(double x, double y) const {
  return nx >= 2 && ny >= 2 && x >= x0_m && x <= x0_m + Width() && y >= y0_m && y <= y0_m + Depth();
}

double HeightGrid::At(double x, double y) const {
  if (nx < 2 || ny < 2) return 0.0;
  const double gx = std::clamp((x - x0_m) / dx_m, 0.0, static_cast<double>(nx - 1));
  const double gy = std::clamp((y - y0_m) / dy_m, 0.0, static_cast<double>(ny - 1));
  const int ix = std::min(static_cast<int>(gx), nx - 2);
  const int iy = std::min(static_cast<int>(gy), ny - 2);
  const double fx = gx - ix, fy = gy - iy;
  const auto z = [&](int i, int j) { return z_m[static_cast<std::size_t>(j) * nx + i]; };
  // The cell's two triangles meet along the (ix, iy)–(ix + 1, iy + 1) diagonal.
  if (fx >= fy)
    return z(ix, iy) + fx * (z(ix + 1, iy) - z(ix, iy)) + fy * (z(ix + 1, iy + 1) - z(ix + 1, iy));
  return z(ix, iy) + fy * (z(ix, iy + 1) - z(ix, iy)) + fx * (z(ix + 1, iy + 1) - z(ix, iy + 1));
}

std::vector<TerrainBox> GenerateBoxes(const TerrainSpec& spec) {
  std::vector<TerrainBox> boxes;
  if (spec.kind != TerrainKind::kBoxes) return boxes;
  spec.Validate();
  const TerrainArea& a = kTerrainArea;
  const double area = (a.x_max - a.x_min) * (a.y_max - a.y_min);
  const auto candidates = static_cast<int>(std::llround(spec.density_per_m2 * area));
  Uniform rng(spec.seed, kBoxSalt);
  boxes.reserve(static_cast<std::size_t>(candidates));
  for (int i = 0; i < candidates; ++i) {
    // Always draw all four numbers, so dropping one box never shifts the others.
    TerrainBox b;
    b.x_m = a.x_min + rng.Next() * (a.x_max - a.x_min);
    b.y_m = a.y_min + rng.Next() * (a.y_max - a.y_min);
    b.yaw_rad = rng.Next() * 0.5 * std::numbers::pi;
    const double u = 1.0 - rng.Next();  // (0, 1]
    b.size_m = spec.box_size_m;
    const double d = b.DistanceTo(0.0, 0.0);
    if (d < kStartZoneRadiusM) continue;  // keep the start zone clear
    const double scale = u * Ramp(d, kStartZoneRadiusM);
    if (scale < 1e-3) continue;  // too thin to matter (and ODE wants a real box); any height
    b.height_m = spec.height_m * scale;
    boxes.push_back(b);
  }
  return boxes;
}

HeightGrid GenerateHeightGrid(const TerrainSpec& spec) {
  HeightGrid g;
  const TerrainArea& a = kTerrainArea;
  g.x0_m = a.x_min;
  g.y0_m = a.y_min;
  if (spec.kind == TerrainKind::kSlope) {
    spec.Validate();
    // The profile depends on y only: two samples across, fine steps along.
    g.nx = 2;
    g.dx_m = a.x_max - a.x_min;
    g.dy_m = 0.05;
    g.ny = SampleCount(a.y_max - a.y_min, g.dy_m);
    g.z_m.resize(static_cast<std::size_t>(g.nx) * g.ny);
    for (int iy = 0; iy < g.ny; ++iy) {
      const double z = SlopeProfile(spec.slope_deg, g.y0_m + iy * g.dy_m);
      g.z_m[static_cast<std::size_t>(iy) * 2] = g.z_m[static_cast<std::size_t>(iy) * 2 + 1] = z;
    }
    return g;
  }
  if (spec.kind != TerrainKind::kHeightField) return g;
  spec.Validate();

  // Value noise: random heights on a lattice of `cell` spacing, blended with smoothstep weights
  // (continuous slope, no ridges), sampled four times finer than the lattice.
  g.dx_m = g.dy_m = std::min(spec.cell_m / 4.0, 0.1);
  g.nx = SampleCount(a.x_max - a.x_min, g.dx_m);
  g.ny = SampleCount(a.y_max - a.y_min, g.dy_m);
  const int lx = static_cast<int>(std::ceil(g.Width() / spec.cell_m)) + 2;
  const int ly = static_cast<int>(std::ceil(g.Depth() / spec.cell_m)) + 2;
  std::vector<double> lattice(static_cast<std::size_t>(lx) * ly);
  Uniform rng(spec.seed, kFieldSalt);
  for (double& v : lattice) v = rng.Next();
  const auto control = [&](int i, int j) { return lattice[static_cast<std::size_t>(j) * lx + i]; };

  // A triangle touching the start zone has every corner within one cell diagonal of it: start
  // the ramp there so the zone itself is exactly flat.
  const double ramp_start = kStartZoneRadiusM + std::hypot(g.dx_m, g.dy_m);
  g.z_m.resize(static_cast<std::size_t>(g.nx) * g.ny);
  for (int iy = 0; iy < g.ny; ++iy) {
    const double y = g.y0_m + iy * g.dy_m;
    const double cy = (y - g.y0_m) / spec.cell_m;
    const int j = static_cast<int>(cy);
    const double wy = SmoothStep(cy - j);
    for (int ix = 0; ix < g.nx; ++ix) {
      const double x = g.x0_m + ix * g.dx_m;
      const double cx = (x - g.x0_m) / spec.cell_m;
      const int i = static_cast<int>(cx);
      const double wx = SmoothStep(cx - i);
      const double low = control(i, j) + wx * (control(i + 1, j) - control(i, j));
      const double high = control(i, j + 1) + wx * (control(i + 1, j + 1) - control(i, j + 1));
      const double noise = low + wy * (high - low);
      g.z_m[static_cast<std::size_t>(iy) * g.nx + ix] =
          spec.height_m * noise * Ramp(std::hypot(x, y), ramp_start);
    }
  }
  return g;
}

double TerrainGeometry::HeightAt(double x, double y) const {
  switch (spec.kind) {
    case TerrainKind::kFlat:
      return 0.0;
    case TerrainKind::kBoxes: {
      double h = 0.0;
      for (const auto& b : boxes) {
        if (b.height_m > h && b.Covers(x, y)) h = b.height_m;
      }
      return h;
    }
    case TerrainKind::kHeightField:
    case TerrainKind::kSlope:
      return grid.Contains(x, y) ? grid.At(x, y) : plane_z_m;
  }
  return 0.0;
}

TerrainGeometry GenerateTerrain(const TerrainSpec& spec) {
  spec.Validate();
  TerrainGeometry t;
  t.spec = spec;
  t.boxes = GenerateBoxes(spec);
  t.grid = GenerateHeightGrid(spec);
  if (!t.grid.z_m.empty()) {
    t.plane_z_m = *std::min_element(t.grid.z_m.begin(), t.grid.z_m.end()) - 1e-3;
  }
  return t;
}

}  // namespace hexapod
