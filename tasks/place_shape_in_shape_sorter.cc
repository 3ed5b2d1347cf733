// place_shape_in_shape_sorter: pick up the named shape (cube, cylinder, triangular prism, star,
// moon) and drop it through its own hole in the shape sorter's top. RLBench's
// place_shape_in_shape_sorter (rlbench/tasks/place_shape_in_shape_sorter.py in the PerAct fork).
//
// Success: the shape is detected in `success`, a 0.16 x 0.16 x 0.1 m box inside the sorter from the
// table up (RLBench: DetectedCondition(shape, success); no NothingGrasped). The sorter's top is
// 13 cm above the table, so a shape counts only once it has gone through the top.
//
// Laid out as RLBench's scene file has it, in the task base's frame (RLBench's default base
// rotation bounds, +-3.14: the file saves its base turned by -3.021 rad, which under a full turn of
// random yaw changes nothing): the sorter (static) centred at (0, -0.15), four 1 cm walls 0.168 m
// apart inside, its 0.2 x 0.2 m top 12 mm thick at z 0.1305-0.1425 with the five holes; the five
// shapes (dynamic) dropped with any yaw into `boundary`, 0.421 x 0.3005 m centred at y = +0.125, at
// least 5 cm apart. The shapes are the file's sizes: the cube 41.8 mm, the cylinder 45.5 mm across
// and 41.8 mm tall, the triangular prism a 45.6 mm equilateral triangle 39.2 mm tall, the star a
// pentagram of 28.65 mm tip radius (54.5 x 51.8 mm) 34.6 mm thick, the moon a crescent 34.8 mm
// across at its widest, 38.8 mm thick.
//
// The holes. The file's `shape_sorter_top` (invisible, respondable) is 50 thin boxes tracing the
// five holes' outlines, but at half the scale of everything else in the fork's file (the fork
// enlarged the shapes and the sorter, not this lid): an 8 cm patch with a 24 mm square hole for
// the 41.8 mm cube, 4.7 cm below the top. Doubled about the sorter's centre, its outlines land on
// the file's five drop points (`%s_drop_point`, within 1.3 mm) and fit the shapes as a shape
// sorter's holes do; the fork's own holes are in its respondable top mesh, which the file does not
// decode. So the holes here are the lid's outlines doubled, each line moved inward by the doubled
// wall's half thickness (0.5 mm): a 47 mm square (2.6 mm clearance around the cube), a 12-gon of
// 27.6 mm apothem (4.9 mm around the cylinder), a 54.2 mm triangle (2.5 mm from each of the
// prism's sides), a slightly irregular pentagram of 46-51 mm tips, and a crescent between circles
// of 37.8 and 41.8 mm radius fitted to the moon outline's two arcs (within 1.6 mm; moved 4.2 mm in,
// off the walls, below). The top is cut
// at every height where an outline has a corner; between two cuts each solid part is a trapezoid
// whose slanted sides are the holes' edges (a box, or a convex mesh prism), so the holes are exactly
// those outlines.
//
// Which shape fits which hole is geometry, as with a real sorter: the star (54.5 mm across its
// tips, 57.3 mm across its circumcircle) does not go through the cube's 47 mm square or the
// cylinder's 12-gon (whose walls are at most 28.6 mm from its centre: the star's tips reach 28.65),
// nor the moon's or the prism's; the moon (65 mm from horn to horn) goes only through its own. As in
// any shape sorter the cylinder also fits the square hole (45.5 < 47 mm) and the prism the square
// and the round ones.
//
// Where this differs from RLBench, and why:
// - MuJoCo 2.2 has no non-convex collision shapes: the star is five convex kites (centre, inner
//   vertex, tip, inner vertex), the moon twelve convex quads between its arcs (outer arc as chords,
//   inner as chords: 0.06 mm of sag), the prism three triangles from its centre, each a convex mesh
//   prism, so each rests on the table on several contacts (one mesh alone gets a single contact
//   in 2.2 and rocks); the cylinder is seen round and touches through six hidden boxes making a
//   12-gon of its radius (a cylinder on a box gets a single contact in 2.2).
// - The file's star and moon collision compounds are half the size of their visuals (the fork
//   doubled the visuals only); here they are their visuals' size, like the other shapes.
// - The sorter's walls stop at the table (the file sinks the box 4.6 cm into it; its floor is
//   there) and the shapes weigh what 1000 kg/m^3 gives (41-73 g), not the file's 0.07-6.6 kg.
// - The expert grasps each shape 1.8 cm above the table, lowers it over its hole, turned to fit,
//   until it is 2 mm through the top (RLBench's waypoint4, 5 mm above the drop point, holds the
//   shape 2.8 cm in), lets go and rises: the shape falls inside.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using Vec2 = Eigen::Vector2d;
using Polygon = std::vector<Vec2>;  // counter-clockwise

// The sorter, in the task base's frame; its body's origin is on the table under its centre and
// everything below is in that frame (heights above the table).
const sim::Vec3 kSorterAt(0.0, -0.15, 0.0);
constexpr double kWallCentre = 0.08402, kWallHalfThickness = 0.005, kWallHalfLength = 0.088;
constexpr double kTopBottom = 0.1305, kTopTop = 0.1425, kTopHalf = 0.1;
const sim::Rgba kSorterColor = {0.894, 0.788, 0.666, 1.0};
// `success`: from 0.67 mm under the table to 10 cm up, 0.16 m square.
const sim::Vec3 kSuccessCentre(0.0, 0.0, 0.04933), kSuccessHalf(0.08, 0.08, 0.05);

// The holes' outlines (the scene file's shape_sorter_top parts, doubled about the sorter's centre,
// moved in by 0.5 mm), in the sorter's frame.
const Polygon kCubeHole = {{-0.0734, 0.0266}, {-0.0264, 0.0266}, {-0.0264, 0.0736}, {-0.0734, 0.0736}};
const Polygon kPrismHole = {{0.05020, 0.02700}, {0.07704, 0.07360}, {0.02287, 0.07360}};
const Polygon kCylinderHole = {{-0.07660, -0.04173}, {-0.07650, -0.05656}, {-0.06904, -0.06933}, {-0.05617, -0.07660},
                               {-0.04134, -0.07650}, {-0.02857, -0.06904}, {-0.02130, -0.05617}, {-0.02140, -0.04134},
                               {-0.02886, -0.02857}, {-0.04173, -0.02120}, {-0.05656, -0.02140}, {-0.06933, -0.02886}};
const Polygon kStarHole = {{-0.00109, -0.04897}, {0.00934, -0.01943}, {0.04912, -0.01631}, {0.01630, 0.00550},
                           {0.02878, 0.04101},   {-0.00060, 0.01887}, {-0.02531, 0.03734}, {-0.01521, 0.00740},
                           {-0.04792, -0.01548}, {-0.01173, -0.01742}};
// The moon's hole: inside the outer circle, outside the inner one (circles fitted to the outline's
// two arcs, 0.5 mm in), moved 4.2 mm towards the sorter's centre: doubled, the outline's outer arc
// reaches 4.9 mm over the walls (to x 0.0839 and y -0.0827; their inner faces are at +-0.079), where
// the moon could not drop in; moved, the moon clears them by 1 mm.
const Vec2 kMoonShift(-0.0035, 0.0023);
const Vec2 kMoonOuterCentre = Vec2(0.0461, -0.0449) + kMoonShift, kMoonInnerCentre = Vec2(0.0132, -0.0162) + kMoonShift;
constexpr double kMoonOuterRadius = 0.0378, kMoonInnerRadius = 0.0418;
// The moon itself is that crescent moved in by this much all round (the file's moon is 34.8 mm
// across at its widest).
constexpr double kMoonClearance = 0.0024;
constexpr int kMoonPieces = 12;

// The shapes' sizes (the scene file's).
constexpr double kCubeHalf = 0.04177 / 2;
constexpr double kCylinderRadius = 0.04549 / 2, kCylinderHalfHeight = 0.04177 / 2;
constexpr double kPrismSide = 0.04556, kPrismHalfHeight = 0.03922 / 2;
constexpr double kStarTipRadius = 0.02865, kStarHalfHeight = 0.0346 / 2;
// A regular pentagram's inner vertices lie at this fraction of its tips' radius.
constexpr double kPentagramInner = 0.381966;
constexpr double kMoonHalfHeight = 0.0388 / 2;

// boundary, in the task base's frame.
const Vec2 kBoundaryCentre(0.0, 0.125), kBoundaryHalf(0.2105, 0.15025);
constexpr double kMinDistance = 0.05;

// One per variation: its name in the instructions, its body, the hole it fits and how it fits.
struct Shape {
  const char* word;
  const char* body;
  double half_height;
  Vec2 footprint_half;  // around the body's origin
  sim::Rgba color;
  // Where the shape's origin goes and how it is turned when it fits its hole (sorter frame), and
  // the turns after which it fits again (0: any turn, a round shape).
  Vec2 hole_centre;
  double hole_yaw;
  double symmetry;
  // The grasp: where the tool goes (in the shape's frame) and the yaw of the fingers' opening
  // relative to the shape's, and the turns of the hand about it that grasp it the same way.
  Vec2 grasp_at;
  double grasp_yaw;
  double grasp_period;
};

double MoonGraspX() {
  // Midway through the crescent's widest part, on its axis.
  const double d = (kMoonOuterCentre - kMoonInnerCentre).norm();
  return 0.5 * ((kMoonOuterRadius - kMoonClearance) + (kMoonInnerRadius + kMoonClearance) - d);
}

// The star's tips point, in its own frame, along +y and every 72 degrees from it; in the hole they
// point on average along -18.55 degrees (+k 72) in the sorter's frame.
constexpr double kStarHoleTip = -18.55 * M_PI / 180;

const std::array<Shape, 5>& Shapes() {
  static const std::array<Shape, 5> shapes = [] {
    const Vec2 moon_axis = kMoonOuterCentre - kMoonInnerCentre;
    const double moon_extent = kMoonOuterRadius - kMoonClearance;
    return std::array<Shape, 5>{{
        {"cube",
         "cube",
         kCubeHalf,
         {kCubeHalf, kCubeHalf},
         {0.0, 0.85, 1.0, 1},
         {-0.0499, 0.0501},
         0.0,
         M_PI / 2,
         {0, 0},
         0.0,
         M_PI / 2},
        {"cylinder",
         "cylinder",
         kCylinderHalfHeight,
         {kCylinderRadius, kCylinderRadius},
         {1.0, 0.41, 1.0, 1},
         {-0.04895, -0.04894},
         0.0,
         0.0,
         {0, 0},
         0.0,
         M_PI / 6},
        // The prism's vertices point along -y, +30 and +150 degrees; its origin is its centroid.
        // The fingers close along its y, on its -y vertex and its +y face, and hold it with its
        // centroid 10 mm from their middle (measured: the vertex's edge sinks into the pad): the
        // grasp is there, so the prism does not slide in the fingers as they close and meet its
        // hole (2.5 mm clearance) 10 mm off, the arm pressed against the top until it gives up.
        {"triangular prism",
         "triangular_prism",
         kPrismHalfHeight,
         {kPrismSide / 2, kPrismSide / std::sqrt(3.0)},
         {1.0, 0.7, 0.7, 1},
         {0.05003, 0.05807},
         0.0026,
         2 * M_PI / 3,
         {0, -0.0100},
         0.0,
         M_PI},
        {"star",
         "star",
         kStarHalfHeight,
         {kStarTipRadius * std::sin(0.4 * M_PI), kStarTipRadius},
         {1.0, 0.988, 0.0, 1},
         {0.00017, -0.00075},
         kStarHoleTip - M_PI / 2,
         2 * M_PI / 5,
         {0, 0},
         0.0,
         M_PI},
        // The moon's origin is its outer arc's centre, its x axis from the inner arc's centre to
        // it; the fingers close across its widest part.
        {"moon",
         "moon",
         kMoonHalfHeight,
         {moon_extent, moon_extent},
         {0.62, 0.988, 0.605, 1},
         kMoonOuterCentre,
         std::atan2(moon_axis.y(), moon_axis.x()),
         2 * M_PI,
         {MoonGraspX(), 0.0},
         M_PI / 2,
         M_PI},
    }};
  }();
  return shapes;
}

// ---- Outlines -------------------------------------------------------------------------------

Polygon RegularPolygon(int n, double circumradius, double first_angle) {
  Polygon p;
  for (int k = 0; k < n; ++k) {
    const double a = first_angle + 2 * M_PI * k / n;
    p.emplace_back(circumradius * std::cos(a), circumradius * std::sin(a));
  }
  return p;
}

// The crescent inside a circle of `outer` radius at `outer_centre` and outside one of `inner`
// radius at `inner_centre`: the outer arc as chords (n of them), then the inner arc back.
Polygon Crescent(const Vec2& outer_centre, double outer, const Vec2& inner_centre, double inner, int n) {
  const Vec2 axis = (outer_centre - inner_centre).normalized();
  const double d = (outer_centre - inner_centre).norm();
  // The horns, in the frame whose origin is the outer centre and x axis `axis`.
  const double hx = (inner * inner - outer * outer - d * d) / (2 * d);
  const double hy = std::sqrt(outer * outer - hx * hx);
  const double outer_horn = std::atan2(hy, hx), inner_horn = std::atan2(hy, hx + d);
  const Vec2 side(-axis.y(), axis.x());
  auto at = [&](const Vec2& c, double r, double a) { return c + r * (std::cos(a) * axis + std::sin(a) * side); };
  Polygon p;
  for (int k = 0; k <= n; ++k) p.push_back(at(outer_centre, outer, -outer_horn + 2 * outer_horn * k / n));
  for (int k = 1; k < n; ++k) p.push_back(at(inner_centre, inner, inner_horn - 2 * inner_horn * k / n));
  return p;
}

// The moon in its own frame (origin: the outer arc's centre, x towards it from the inner's).
Polygon MoonOutline() {
  const double d = (kMoonOuterCentre - kMoonInnerCentre).norm();
  return Crescent({0, 0}, kMoonOuterRadius - kMoonClearance, {-d, 0}, kMoonInnerRadius + kMoonClearance, kMoonPieces);
}

Polygon MoonHole() { return Crescent(kMoonOuterCentre, kMoonOuterRadius, kMoonInnerCentre, kMoonInnerRadius, 24); }

// ---- The top with its holes --------------------------------------------------------------------

using Intervals = std::vector<std::pair<double, double>>;

// Where the horizontal line at height y is inside the polygon.
Intervals Inside(const Polygon& p, double y) {
  std::vector<double> xs;
  for (size_t k = 0; k < p.size(); ++k) {
    const Vec2& a = p[k];
    const Vec2& b = p[(k + 1) % p.size()];
    if ((a.y() <= y) != (b.y() <= y)) xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
  }
  std::sort(xs.begin(), xs.end());
  Intervals in;
  for (size_t k = 0; k + 1 < xs.size(); k += 2) in.emplace_back(xs[k], xs[k + 1]);
  return in;
}

// Where the line at height y is solid: outside every hole, within the top.
Intervals SolidAt(const std::vector<Polygon>& holes, double y) {
  Intervals open;
  for (const Polygon& h : holes) {
    const Intervals in = Inside(h, y);
    open.insert(open.end(), in.begin(), in.end());
  }
  std::sort(open.begin(), open.end());
  Intervals solid;
  double x = -kTopHalf;
  for (const auto& [lo, hi] : open) {
    if (lo > x) solid.emplace_back(x, lo);
    x = std::max(x, hi);
  }
  if (x < kTopHalf) solid.emplace_back(x, kTopHalf);
  return solid;
}

std::vector<Polygon> Holes() { return {kCubeHole, kCylinderHole, kPrismHole, kStarHole, MoonHole()}; }

// ---- The shapes' convex pieces ----------------------------------------------------------------

// A prism over a convex counter-clockwise polygon, from -half_height to +half_height.
sim::Mesh PrismMesh(const std::string& name, const Polygon& outline, double half_height) {
  sim::Mesh mesh;
  mesh.name = name;
  const int n = static_cast<int>(outline.size());
  for (double z : {-half_height, half_height}) {
    for (const Vec2& v : outline) {
      mesh.vertices.insert(mesh.vertices.end(),
                           {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(z)});
    }
  }
  for (int k = 1; k + 1 < n; ++k) {
    mesh.faces.insert(mesh.faces.end(), {0, k + 1, k});          // bottom, seen from below
    mesh.faces.insert(mesh.faces.end(), {n, n + k, n + k + 1});  // top
  }
  for (int k = 0; k < n; ++k) {
    const int j = (k + 1) % n;
    mesh.faces.insert(mesh.faces.end(), {k, j, n + j});
    mesh.faces.insert(mesh.faces.end(), {k, n + j, n + k});
  }
  return mesh;
}

// Adds the convex pieces as mesh geoms of the body.
void AddPieces(sim::SceneBuilder& builder, sim::Body& body, const std::vector<Polygon>& pieces, double half_height,
               const sim::Rgba& color) {
  for (size_t k = 0; k < pieces.size(); ++k) {
    const std::string name = body.name + "_piece" + std::to_string(k);
    builder.AddMesh(PrismMesh(name, pieces[k], half_height));
    sim::Geom g;
    g.name = name;
    g.type = sim::GeomType::kMesh;
    g.mesh = name;
    g.rgba = color;
    body.geoms.push_back(g);
  }
}

std::vector<Polygon> PrismPieces() {
  const Polygon t = RegularPolygon(3, kPrismSide / std::sqrt(3.0), -M_PI / 2);
  std::vector<Polygon> pieces;
  for (int k = 0; k < 3; ++k) pieces.push_back({Vec2::Zero(), t[k], t[(k + 1) % 3]});
  return pieces;
}

std::vector<Polygon> StarPieces() {
  const Polygon tips = RegularPolygon(5, kStarTipRadius, M_PI / 2);
  const Polygon inner = RegularPolygon(5, kPentagramInner * kStarTipRadius, M_PI / 2 + M_PI / 5);
  std::vector<Polygon> kites;
  for (int k = 0; k < 5; ++k) kites.push_back({Vec2::Zero(), inner[(k + 4) % 5], tips[k], inner[k]});
  return kites;
}

std::vector<Polygon> MoonPieces() {
  const Polygon m = MoonOutline();  // n + 1 outer points, then n - 1 inner ones back
  const int n = kMoonPieces;
  auto inner = [&](int k) { return k == 0 ? m[0] : k == n ? m[n] : m[2 * n - k]; };
  std::vector<Polygon> quads;
  for (int k = 0; k < n; ++k) {
    Polygon q = {m[k], m[k + 1]};
    if (k + 1 < n) q.push_back(inner(k + 1));
    if (k > 0) q.push_back(inner(k));
    quads.push_back(q);
  }
  return quads;
}

// The top as convex pieces, exactly: cut at every height where a hole has a vertex, each band's
// solid parts are trapezoids whose slanted sides are the holes' edges (boxes where they are
// upright, convex mesh prisms elsewhere).
std::vector<sim::Geom> TopWithHoles(sim::SceneBuilder& builder) {
  const std::vector<Polygon> holes = Holes();
  std::vector<double> ys = {-kTopHalf, kTopHalf};
  for (const Polygon& h : holes) {
    for (const Vec2& v : h) ys.push_back(v.y());
  }
  std::sort(ys.begin(), ys.end());
  constexpr double kInsideBand = 1e-7;
  const double half_thickness = (kTopTop - kTopBottom) / 2, z = (kTopTop + kTopBottom) / 2;
  std::vector<sim::Geom> geoms;
  for (size_t k = 0; k + 1 < ys.size(); ++k) {
    const double y0 = ys[k], y1 = ys[k + 1];
    if (y1 - y0 < 1e-5) continue;
    const Intervals bottom = SolidAt(holes, y0 + kInsideBand), top = SolidAt(holes, y1 - kInsideBand);
    if (bottom.size() != top.size()) throw std::logic_error("shape sorter top: holes overlap");
    for (size_t i = 0; i < bottom.size(); ++i) {
      const auto [b0, b1] = bottom[i];
      const auto [t0, t1] = top[i];
      const std::string name = "shape_sorter_top_" + std::to_string(geoms.size());
      if (std::abs(b0 - t0) < 1e-9 && std::abs(b1 - t1) < 1e-9) {
        geoms.push_back(Box({.name = name,
                             .half = {(b1 - b0) / 2, (y1 - y0) / 2, half_thickness},
                             .pos = {(b0 + b1) / 2, (y0 + y1) / 2, z},
                             .rgba = kSorterColor}));
        continue;
      }
      Polygon quad = {{b0, y0}, {b1, y0}, {t1, y1}, {t0, y1}};
      if (b1 - b0 < 1e-6) quad.erase(quad.begin() + 1);
      if (t1 - t0 < 1e-6) quad.pop_back();
      if (quad.size() < 3) continue;
      builder.AddMesh(PrismMesh(name, quad, half_thickness));
      sim::Geom g;
      g.name = name;
      g.type = sim::GeomType::kMesh;
      g.mesh = name;
      g.pos = {0, 0, z};
      g.rgba = kSorterColor;
      geoms.push_back(g);
    }
  }
  return geoms;
}

// ---- The task --------------------------------------------------------------------------------

// The expert: the fingertips this far above the table when grasping; the approach above; the
// shape's bottom this far above the top while carried; the fingertips this far above the top
// when it lets go (the shape's bottom is then 1.8 cm lower: through the 12 mm top).
constexpr double kGripAboveTable = 0.018;
constexpr double kApproach = 0.10;
constexpr double kCarryClearance = 0.02;
constexpr double kReleaseClearance = 0.004;
constexpr double kMaxReach = 0.7;
// Joint 7's range is about +-2.9 rad; the expert keeps its estimate inside this.
constexpr double kWristLimit = 2.6;

double YawOf(const sim::Quat& q) {
  const sim::Vec3 x = q * sim::Vec3::UnitX();
  return std::atan2(x.y(), x.x());
}

class PlaceShapeInShapeSorter : public Task {
 public:
  std::string name() const override { return "place_shape_in_shape_sorter"; }
  int variation_count() const override { return static_cast<int>(Shapes().size()); }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string s = Shapes()[variation].word;
    return {"put the " + s + " in the shape sorter", "pick up the " + s + " and put it in the sorter",
            "place the " + s + " into its slot in the shape sorter", "slot the " + s + " into the shape sorter"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body sorter;
    sorter.name = "shape_sorter";
    sorter.pos = kSorterAt;
    const double wall_half_height = kTopBottom / 2;
    for (int side : {-1, 1}) {
      sorter.geoms.push_back(Box({.name = std::string("shape_sorter_wall_x") + (side < 0 ? "n" : "p"),
                                  .half = {kWallHalfThickness, kWallHalfLength, wall_half_height},
                                  .pos = {side * kWallCentre, 0, wall_half_height},
                                  .rgba = kSorterColor}));
      sorter.geoms.push_back(Box({.name = std::string("shape_sorter_wall_y") + (side < 0 ? "n" : "p"),
                                  .half = {kWallHalfLength, kWallHalfThickness, wall_half_height},
                                  .pos = {0, side * kWallCentre, wall_half_height},
                                  .rgba = kSorterColor}));
    }
    for (sim::Geom& g : TopWithHoles(builder)) sorter.geoms.push_back(g);
    base.children.push_back(sorter);

    for (size_t k = 0; k < Shapes().size(); ++k) {
      const Shape& s = Shapes()[k];
      sim::Body body;
      body.name = s.body;
      // Apart until the episode places them (overlapping pieces at compile time fill MuJoCo's
      // contact buffer).
      body.pos = {0.2 * static_cast<double>(k), 0.0, 2.0};
      body.joints.push_back(sim::FreeJoint(std::string(s.body) + "_free"));
      const std::string b = s.body;
      if (b == "cube") {
        body.geoms.push_back(Box({.name = "cube", .half = sim::Vec3::Constant(kCubeHalf), .rgba = s.color}));
      } else if (b == "cylinder") {
        body.geoms.push_back(parts::VisualShell(parts::Cylinder(
            {.name = "cylinder", .radius = kCylinderRadius, .half_length = kCylinderHalfHeight, .rgba = s.color})));
        // Six boxes turned by 30 degrees each: a 12-gon whose corners are on the cylinder.
        const double apothem = kCylinderRadius * std::cos(M_PI / 12);
        for (int k = 0; k < 6; ++k) {
          body.geoms.push_back(
              parts::CollisionOnly(Box({.name = "cylinder_box" + std::to_string(k),
                                        .half = {apothem, apothem * std::tan(M_PI / 12), kCylinderHalfHeight},
                                        .quat = parts::Yaw(k * M_PI / 6),
                                        .mass = 0.0})));
        }
      } else if (b == "triangular_prism") {
        AddPieces(builder, body, PrismPieces(), s.half_height, s.color);
      } else if (b == "star") {
        AddPieces(builder, body, StarPieces(), s.half_height, s.color);
      } else {
        AddPieces(builder, body, MoonPieces(), s.half_height, s.color);
      }
      builder.AddBody(body);
      builder.AddGraspable(s.body);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    for (int k = 0; k < static_cast<int>(Shapes().size()); ++k) {
      const Shape& s = Shapes()[k];
      const parts::SpawnBoundary::Placement at = boundary.Place(rng, s.footprint_half, kMinDistance);
      const sim::Vec3 p = e.ToWorld({at.position.x(), at.position.y(), s.half_height + parts::kRestGap});
      e.PlaceFree(s.body, p, e.ToWorld(parts::Yaw(at.yaw)));
      if (k == e.variation()) parts::RequireReach(e, p, 0.3, kMaxReach);
    }
    parts::RequireReach(e, e.ToWorld(HoleCentre(Shapes()[e.variation()])), 0.3, kMaxReach);
    // The expert's grasp, chosen as it chooses it: one must keep the hand clear and the wrist in
    // range, or the placement is redrawn.
    e.sim().Forward();  // the poses just written, for the check
    if (Choose(e).cost > kWristLimit) throw PlacementError("no grasp keeps the hand clear and the wrist in range");
  }

  ConditionPtr Success(const Episode& e) const override {
    return Detected(Shapes()[e.variation()].body, Volume{"shape_sorter", kSuccessCentre, kSuccessHalf});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // The reset checked that a grasp keeps the wrist in range (InitEpisode); after the shapes
    // settle the best one is taken even if it has drifted past that, so this never throws.
    const Plan plan = Choose(e);
    const sim::Quat take_q = TopDownGrasp(plan.take), put_q = TopDownGrasp(plan.put);
    return {
        Keyframe({plan.grasp.x(), plan.grasp.y(), plan.grasp.z() + kApproach}, take_q, true),
        Keyframe(plan.grasp, take_q, false, true),
        Keyframe({plan.grasp.x(), plan.grasp.y(), plan.carry_z}, take_q, false, true),
        Keyframe({plan.over.x(), plan.over.y(), plan.carry_z}, put_q, false),
        Keyframe(plan.over, put_q, false, true),
        Keyframe(plan.over, put_q, true, true),
        Keyframe({plan.over.x(), plan.over.y(), plan.carry_z + kApproach}, put_q, true, true),
    };
  }

 private:
  // The expert's grasp and where it lets go, and the cost of the best grasp (its wrist estimate;
  // 100 more when the hand is not clear of the other shapes and the sorter).
  struct Plan {
    sim::Vec3 grasp, over;
    double carry_z, take, put, cost;
  };
  static Plan Choose(const Episode& e) {
    const Shape& s = Shapes()[e.variation()];
    const double table = sim::TableGeometry::kTopZ;
    const sim::Pose pose = e.BodyPose(s.body);
    const double yaw = YawOf(pose.orientation);
    const sim::Vec3 hole = e.ToWorld(HoleCentre(s));
    const double top = hole.z() + kTopTop;

    const double grasp_z = table + kGripAboveTable + parts::kToolAboveFingertips;
    const double bottom_below_tool = grasp_z - (pose.position.z() - s.half_height);
    const double release_z = top + kReleaseClearance + parts::kToolAboveFingertips;
    const sim::Vec3 grasp_xy = pose.position + parts::Yaw(yaw) * sim::Vec3(s.grasp_at.x(), s.grasp_at.y(), 0);
    Plan plan;
    plan.grasp = {grasp_xy.x(), grasp_xy.y(), grasp_z};
    plan.carry_z = top + kCarryClearance + bottom_below_tool;

    // The other shapes and the sorter, for the hand going down to grasp.
    std::vector<parts::Column> around;
    for (const Shape& o : Shapes()) {
      if (o.body != s.body) around.push_back({e.BodyPose(o.body).position, o.footprint_half.norm()});
    }
    // The sorter's top as the circle around its square (its corners reach kTopHalf * sqrt 2: with
    // the inscribed circle the hand caught a corner going down to the moon in one training scene).
    around.push_back({e.ToWorld(kSorterAt), kTopHalf * std::sqrt(2.0)});

    // Of the equivalent grasps and the turns after which the shape fits, the one whose hand stays
    // clear and whose wrist stays nearest the middle of its range.
    const double fit_yaw = e.base_yaw() + s.hole_yaw;
    plan.cost = std::numeric_limits<double>::infinity();
    double turned = 0;
    const int grasps = static_cast<int>(std::lround(2 * M_PI / s.grasp_period));
    const int turns = s.symmetry > 0 ? static_cast<int>(std::lround(2 * M_PI / s.symmetry)) : 1;
    for (int k = 0; k < grasps; ++k) {
      const double g = parts::WrapAngle(yaw + s.grasp_yaw + k * s.grasp_period);
      for (int j = 0; j < turns; ++j) {
        const double turn = s.symmetry > 0 ? parts::WrapAngle(fit_yaw + j * s.symmetry - yaw) : 0.0;
        const double p = g + turn;
        const sim::Vec3 over = HoldOver(s, hole, yaw + turn, release_z);
        const double wrist =
            std::max(std::abs(parts::WristEstimate(e, plan.grasp, g)), std::abs(parts::WristEstimate(e, over, p)));
        const bool clear = parts::GraspClearance(plan.grasp, g, around) > 0.005;
        const double cost = (clear ? 0.0 : 100.0) + wrist;
        if (cost < plan.cost) {
          plan.cost = cost;
          plan.take = g;
          plan.put = p;
          turned = yaw + turn;
        }
      }
    }
    plan.over = HoldOver(s, hole, turned, release_z);
    return plan;
  }
  static sim::Vec3 HoleCentre(const Shape& s) {
    return kSorterAt + sim::Vec3(s.hole_centre.x(), s.hole_centre.y(), 0.0);
  }
  // The tool over the hole when the shape, turned to `shape_yaw`, has its origin over the hole's.
  static sim::Vec3 HoldOver(const Shape& s, const sim::Vec3& hole, double shape_yaw, double z) {
    const sim::Vec3 at = hole + parts::Yaw(shape_yaw) * sim::Vec3(s.grasp_at.x(), s.grasp_at.y(), 0);
    return {at.x(), at.y(), z};
  }
};

}  // namespace

std::unique_ptr<Task> Make_place_shape_in_shape_sorter() { return std::make_unique<PlaceShapeInShapeSorter>(); }

}  // namespace mjbench::tasks
