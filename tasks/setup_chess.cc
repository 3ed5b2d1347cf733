// setup_chess: put the chess pieces moved off their squares back where a game starts. COLOSSEUM's
// setup_chess, the same as RLBench's (rlbench/tasks/setup_chess.py in RLBench's repository).
//
// Variations: 3; variation i moves 1 + i % 3 of the 32 pieces, which ones drawn at random without
// replacement (RLBench: np.random.choice), each to its own square of the board's two middle rows
// (RLBench: random.sample over 8 files x 2 rows, the square's centre at x -0.16759 + 0.047888 dx,
// y -0.071825 + 0.047888 dy in the board's frame, dy 1 or 2), standing as it stood. Success:
// nothing grasped and every piece detected by its own detector, a 0.02 m square 1 cm tall from
// 6 mm below the board's top at the piece's starting place (RLBench's init_task moves detector
// k to piece k's place: NothingGrasped + 32 DetectedCondition). A piece counts when any part of
// its collision box is inside: its centre up to 28 mm off along the board's rows or columns.
//
// Laid out as RLBench's scene file has it, in the task base's frame: the board (chess_board_base,
// static, 0.4188 m square, 21.7 mm thick, its top at z 0.0196) at the base, the board of
// setup_checkers; white's pieces at y < 0 (back rank y -0.1665, pawns -0.1186), black's at y > 0
// (pawns 0.1208, back rank 0.1687), each at the file's x and y; each piece's collision shape is
// the file's box (`<colour>_<piece>_dynamic`: about 36 mm square, 53.9 mm tall for a rook, 61.8 a
// pawn, 70.7 a knight, 77.9 a bishop, 82.9 the queen, 87.8 the king) with the file's mass
// (70-113 g).
//
// The expert moves the pieces in the order drawn (RLBench's order) unless one cannot be taken yet
// (see below): for each, 9.3 cm above its grasp (waypoint0), down and close (waypoint1), back up
// (waypoint2), 8.1 cm above its release (waypoint3), down and let go (waypoint4), back up: 6
// keyframes a piece. The hand opens along the board's rows or columns, whichever its fingers and
// body clear; the fingertips close 20 mm below the piece's top. A piece is let go as low as the
// open fingers clear its neighbours: the pads of a hand closed on a 36 mm piece reach 30 mm from
// its centre, where the neighbouring pieces' faces are (29.9 mm), so an open hand cannot stand
// beside a piece in a full rank. Unscaled, a king is set down, a queen drops 3 mm, a bishop 8 mm,
// a knight 1.5 cm, a pawn 1.6-2.4 cm and a rook 3.2 cm onto its square (RLBench drops every piece from
// 10 cm: its waypoint4 is 0.1 above the piece's place). Above the release (waypoint3) the carried
// piece's underside is at least 1 cm above the pieces round its square.
//
// Where this differs from RLBench, and why:
// - Only the moved pieces are free bodies, as in setup_checkers and for its reason (MuJoCo 2.2's
//   solver works on dense matrices: 24 free checkers ran at under a third of unplug_charger's
//   speed). The compiled scene holds three free stand-ins (`displaced_piece0-2`, the most a
//   variation moves), each shaped by the episode as the piece it stands for (its box, mass and
//   look); the piece's own body, static on its square otherwise, goes under the table. The pieces
//   left on their squares cannot be knocked over, where RLBench's are dynamic. Piece k's success
//   is its body's: the stand-in or the static one.
// - The expert lets a piece go just above its neighbours rather than 10 cm above its place: let
//   go 10 cm up, one of the nine pieces of three test episodes (variation 2) landed upside down
//   8 cm from its square. It also moves a piece later when both of its grasps are blocked by
//   other moved pieces (one in its row beside it, one in the other middle row beside it).
// - The free pieces stand on four hidden 1 mm spheres at their underside's corners (a box flush
//   on a box can get MuJoCo 2.2's deep contact: tasks/README.md); their boxes touch the robot,
//   objects and other pieces but not the board or the table. Their contacts are stiff, as
//   setup_checkers' checkers.
// - The pieces rest on the board's top; the file's stand 1 mm (white) and 4 mm (black) into it.
// - The pieces are seen as turned primitives (plinth, column, head, crown) inside their boxes, not
//   the file's meshes; the board's squares are a checker texture (setup_checkers'). The board and
//   its squares are 4 x 4 tiles: the distractor factor keeps its objects clear of each geom's
//   bounding sphere, and the whole board's (0.3 m) left no room for four (5 of 25 resets found a
//   placement, 21 with the tiles, 22 with the base's wider y range below).
// - RLBench drops the task base anywhere with any yaw; here the base is drawn 0.12-0.32 m along
//   the table and within 0.18 m of its middle (any yaw), and a placement is drawn again when the
//   board comes within 0.2 m of the arm's base or a grasp or release lies outside the arm's
//   comfortable reach (0.32-0.72 m).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kPieces = 32;
constexpr int kMaxDisplaced = 3;  // RLBench's MAX_DISPLACEMENTS

// The board (chess_board_base's cuboid) in the task base's frame, and its squares.
constexpr double kBoardHalf = 0.41876 / 2;
constexpr double kBoardHalfZ = 0.02165 / 2;
constexpr double kBoardCentreZ = 0.00878;
constexpr double kBoardTop = kBoardCentreZ + kBoardHalfZ;  // 0.01961
constexpr double kSquare = 0.04789;
constexpr double kColumn0 = -0.16783;
constexpr double kRow0 = 0.16872;
// Where init_episode puts a moved piece: file dx, row dy (1 or 2) of the middle rows.
constexpr double kDisplacedX0 = -0.16759;
constexpr double kDisplacedY0 = -0.071825;
constexpr double kDisplacedStep = 0.047888;

// The detectors: 0.02 m squares 1 cm tall from z 0.01362.
constexpr double kDetectorHalf = 0.01;
constexpr double kDetectorBottom = 0.01362;
constexpr double kDetectorHalfZ = 0.005;

enum Kind { kPawn, kRook, kKnight, kBishop, kQueen, kKing };
struct KindShape {
  double x, y, z;  // the file's box edges
  double mass;
};
// The file's `_dynamic` cuboids, by kind.
constexpr std::array<KindShape, 6> kKinds = {{
    {0.03589, 0.03602, 0.06182, 0.0799},  // pawn
    {0.03591, 0.03593, 0.05388, 0.0695},  // rook
    {0.03635, 0.03739, 0.07066, 0.0960},  // knight
    {0.03631, 0.03634, 0.07785, 0.1027},  // bishop
    {0.03592, 0.03592, 0.08288, 0.1069},  // queen
    {0.03589, 0.03592, 0.08783, 0.1132},  // king
}};

struct Piece {
  const char* name;
  Kind kind;
  double x, y;  // the file's place, task base frame
};
// RLBench's order (COLORS x PIECES): piece k has detector k.
constexpr std::array<Piece, kPieces> kPiecesAt = {{
    {"white_king", kKing, 0.02373, -0.16541},
    {"white_kingside_bishop", kBishop, 0.07161, -0.16651},
    {"white_kingside_rook", kRook, 0.16738, -0.16650},
    {"white_kingside_knight", kKnight, 0.11949, -0.16651},
    {"white_pawn_a", kPawn, -0.16781, -0.11862},
    {"white_pawn_b", kPawn, -0.11992, -0.11862},
    {"white_pawn_c", kPawn, -0.07204, -0.11862},
    {"white_pawn_d", kPawn, -0.02416, -0.11862},
    {"white_pawn_e", kPawn, 0.02373, -0.11862},
    {"white_pawn_f", kPawn, 0.07161, -0.11862},
    {"white_pawn_g", kPawn, 0.11950, -0.11862},
    {"white_pawn_h", kPawn, 0.16738, -0.11862},
    {"white_queen", kQueen, -0.02421, -0.16649},
    {"white_queenside_bishop", kBishop, -0.07204, -0.16651},
    {"white_queenside_knight", kKnight, -0.11993, -0.16650},
    {"white_queenside_rook", kRook, -0.16781, -0.16539},
    {"black_king", kKing, 0.02373, 0.16868},
    {"black_kingside_bishop", kBishop, 0.07161, 0.16868},
    {"black_kingside_rook", kRook, 0.16738, 0.16868},
    {"black_kingside_knight", kKnight, 0.11950, 0.16868},
    {"black_pawn_a", kPawn, -0.16781, 0.12079},
    {"black_pawn_b", kPawn, -0.11992, 0.12079},
    {"black_pawn_c", kPawn, -0.07281, 0.12079},
    {"black_pawn_d", kPawn, -0.02416, 0.12079},
    {"black_pawn_e", kPawn, 0.02373, 0.12079},
    {"black_pawn_f", kPawn, 0.07161, 0.12079},
    {"black_pawn_g", kPawn, 0.11949, 0.12079},
    {"black_pawn_h", kPawn, 0.16738, 0.12079},
    {"black_queen", kQueen, -0.02416, 0.16868},
    {"black_queenside_bishop", kBishop, -0.07204, 0.16868},
    {"black_queenside_knight", kKnight, -0.11992, 0.16868},
    {"black_queenside_rook", kRook, -0.16781, 0.16868},
}};

// The free pieces' contacts (setup_checkers' checkers').
constexpr char kPieceSolref[] = "0.004 1";
constexpr char kPieceSolimp[] = "0.99 0.99 0.001";
constexpr double kFootRadius = 0.001;
constexpr double kFootInset = 0.003;  // from the box's sides
// Contact class of the pieces' boxes: they touch the robot, objects and each other, not the
// board or the table (the free pieces' feet do).
constexpr int kPieceSide = 16;

// The expert.
constexpr double kAboveGrasp = 0.0934;     // waypoint0 above waypoint1
constexpr double kAboveRelease = 0.081;    // waypoint3 above waypoint4
constexpr double kGripBelowTop = 0.020;    // the fingertips close this far below the piece's top
constexpr double kReleaseOffsetX = 0.001;  // RLBench's waypoint4: 1 mm towards the board's -x
constexpr double kClearance = 0.004;       // fingers and hand above what stands under them
constexpr double kCarryClearance = 0.01;   // a carried piece above the pieces round its square
// The Panda's fingers (panda.urdf): 12 mm thick, 20 mm wide, 50 mm from fingertip to hand.
constexpr double kFingerThickness = 0.012;
constexpr double kFingerHalfWidth = 0.01;
constexpr double kFingerLength = 0.05;
constexpr double kOpenPadHalf = 0.04;

// Placement.
constexpr double kBoardFromRobot = 0.2;
constexpr double kMinReach = 0.32, kMaxReach = 0.72;

const sim::Rgba kWhitePiece = {0.93, 0.90, 0.82, 1.0};
const sim::Rgba kBlackPiece = {0.13, 0.12, 0.12, 1.0};
const sim::Rgba kBoardWood = {0.80, 0.66, 0.46, 1.0};
const sim::Rgba kLightSquare = {0.93, 0.87, 0.74, 1.0};
const sim::Rgba kDarkSquare = {0.30, 0.20, 0.13, 1.0};

constexpr double kUnderTable = 0.3;  // where a static piece taken off the board goes (below it)
constexpr double kShelfTop = 0.3;    // the hidden shelf for unused stand-ins (world z)

std::string Slot(int s) { return "displaced_piece" + std::to_string(s); }
int Displaced(int variation) { return 1 + variation % kMaxDisplaced; }
bool IsWhite(int k) { return k < 16; }
sim::Vec3 Home(int k) { return {kPiecesAt[k].x, kPiecesAt[k].y, kBoardTop}; }
sim::Vec3 ParkedAt(int s) { return {sim::TableGeometry::kCenterX, -0.1 + 0.1 * s, kShelfTop + parts::kRestGap}; }

// A piece's look inside its box (origin at the underside's centre), scaled by s: a plinth, a
// column, a head and a crown (the rook's battlement, the knight's muzzle, the king's cross).
struct LookPart {
  sim::Vec3 size;  // MuJoCo sizes
  sim::Vec3 pos;
};
std::array<LookPart, 4> Look(Kind kind, bool white, double s) {
  const KindShape& k = kKinds[kind];
  const double h = k.z, r = 0.5 * std::min(k.x, k.y);
  const double plinth = 0.008;
  double column_r = 0.009, column_top = h - 0.016, head_r = 0.01, head_z = h - 0.01;
  sim::Vec3 crown(0.0005, 0.0005, 0.0005), crown_at(0, 0, head_z);
  switch (kind) {
    case kPawn:
      break;
    case kRook:
      column_r = 0.012, column_top = h - 0.01, head_r = 0.0005, head_z = h - 0.01;
      crown = {0.015, 0.015, 0.005}, crown_at = {0, 0, h - 0.005};
      break;
    case kKnight:
      column_r = 0.011, column_top = h - 0.028, head_r = 0.011, head_z = h - 0.024;
      crown = {0.007, 0.016, 0.008}, crown_at = {0, (white ? 1 : -1) * 0.004, h - 0.009};
      break;
    case kBishop:
      column_r = 0.009, column_top = h - 0.024, head_r = 0.011, head_z = h - 0.016;
      crown = {0.003, 0.003, 0.003}, crown_at = {0, 0, h - 0.003};
      break;
    case kQueen:
      column_r = 0.010, column_top = h - 0.026, head_r = 0.012, head_z = h - 0.018;
      crown = {0.011, 0.011, 0.003}, crown_at = {0, 0, h - 0.004};
      break;
    case kKing:
      column_r = 0.011, column_top = h - 0.030, head_r = 0.012, head_z = h - 0.024;
      crown = {0.0025, 0.0075, 0.006}, crown_at = {0, 0, h - 0.006};
      break;
  }
  const double column_half = 0.5 * (column_top - plinth);
  return {{{s * sim::Vec3(r - 0.0005, 0.5 * plinth, 0), s * sim::Vec3(0, 0, 0.5 * plinth)},
           {s * sim::Vec3(column_r, column_half, 0), s * sim::Vec3(0, 0, plinth + column_half)},
           {s * sim::Vec3(head_r, 0, 0), s * sim::Vec3(0, 0, head_z)},
           {s * crown, s * crown_at}}};
}
const char* const kLookNames[4] = {"_plinth", "_column", "_head", "_crown"};

// The geoms of a piece (static or free), compiled as `kind`.
std::vector<sim::Geom> PieceGeoms(const std::string& name, Kind kind, bool white) {
  const KindShape& k = kKinds[kind];
  const sim::Rgba& colour = white ? kWhitePiece : kBlackPiece;
  const std::array<LookPart, 4> look = Look(kind, white, 1.0);
  std::vector<sim::Geom> geoms;
  geoms.push_back(parts::VisualOnly(parts::Cylinder({.name = name + kLookNames[0],
                                                     .radius = look[0].size.x(),
                                                     .half_length = look[0].size.y(),
                                                     .pos = look[0].pos,
                                                     .rgba = colour})));
  geoms.push_back(parts::VisualOnly(parts::Cylinder({.name = name + kLookNames[1],
                                                     .radius = look[1].size.x(),
                                                     .half_length = look[1].size.y(),
                                                     .pos = look[1].pos,
                                                     .rgba = colour})));
  geoms.push_back(parts::VisualOnly(
      parts::Sphere({.name = name + kLookNames[2], .radius = look[2].size.x(), .pos = look[2].pos, .rgba = colour})));
  geoms.push_back(parts::VisualOnly(
      parts::Box({.name = name + kLookNames[3], .half = look[3].size, .pos = look[3].pos, .rgba = colour})));
  geoms.push_back(parts::CollisionOnly(parts::Box(
      {.name = name + "_box", .half = {k.x / 2, k.y / 2, k.z / 2}, .pos = {0, 0, k.z / 2}, .mass = k.mass})));
  return geoms;
}
std::array<sim::Vec3, 4> FeetAt(const KindShape& k, double s) {
  const double fx = s * k.x / 2 - kFootInset, fy = s * k.y / 2 - kFootInset;
  return {sim::Vec3(fx, fy, kFootRadius), sim::Vec3(-fx, fy, kFootRadius), sim::Vec3(-fx, -fy, kFootRadius),
          sim::Vec3(fx, -fy, kFootRadius)};
}

// What stands on the board, for the expert's clearance checks (task base frame, axis aligned).
struct Standing {
  double x, y, hx, hy, top;
};

class SetupChess : public Task {
 public:
  std::string name() const override { return "setup_chess"; }
  int variation_count() const override { return kMaxDisplaced; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.12, -0.18, sim::TableGeometry::kTopZ), sim::Vec3(0.32, 0.18, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override {
    ColosseumObjects o;
    for (const Piece& p : kPiecesAt) o.manipulated.push_back(p.name);
    o.receivers = {"chess_board_base", "chess_board_squares"};
    return o;
  }

  std::vector<std::string> Instructions(int variation) const override {
    const int n = Displaced(variation);
    const std::string first =
        n == 1 ? std::string("place the remaining chess piece in its initial position on the board")
               : "place the " + std::to_string(n) + " remaining chess pieces in their initial positions on the board";
    return {first,
            "prepare the chessboard",
            "get the chessboard ready for a game of chess",
            "setup the chessboard",
            "setup chess",
            "arrange the chess pieces ready for a game",
            "get chess pieces ready"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body board;
    board.name = "chess_board_base";
    // The board and its squares in 4 x 4 tiles: the distractor factor keeps its objects clear of
    // each geom's bounding sphere, and the whole board's (0.3 m) left no room on the table.
    constexpr int kTiles = 4;
    const double tile_half = kBoardHalf / kTiles;
    for (int i = 0; i < kTiles * kTiles; ++i) {
      sim::Geom slab = parts::Box({.name = "chess_board_base_geom" + std::to_string(i),
                                   .half = {tile_half, tile_half, kBoardHalfZ},
                                   .pos = {(2 * (i % kTiles) - kTiles + 1) * tile_half,
                                           (2 * (i / kTiles) - kTiles + 1) * tile_half, kBoardCentreZ},
                                   .rgba = kBoardWood});
      slab.contype = sim::contact::kFixture;
      slab.conaffinity = sim::contact::kObject;
      board.geoms.push_back(slab);
    }
    builder.document().textures.push_back({"chess_squares_tex",
                                           "2d",
                                           "checker",
                                           {kLightSquare[0], kLightSquare[1], kLightSquare[2]},
                                           {kDarkSquare[0], kDarkSquare[1], kDarkSquare[2]},
                                           256,
                                           256});
    // Each tile of squares shows MuJoCo's 2 x 2 builtin checker once: 2 x 2 squares.
    builder.AddMaterial({"chess_squares_mat", {1, 1, 1, 1}, 0.1, 0.1, 0.0, "chess_squares_tex", {1, 1}});
    sim::Body squares_body;
    squares_body.name = "chess_board_squares";
    // Static and seen only; MuJoCo still asks every body for a mass.
    squares_body.inertial = sim::Inertial{sim::Vec3(0, 0, kBoardTop), 0.001, {1e-6, 1e-6, 1e-6, 0, 0, 0}};
    for (int i = 0; i < kTiles * kTiles; ++i) {
      sim::Geom squares =
          parts::VisualOnly(parts::Box({.name = "chess_board_squares" + std::to_string(i),
                                        .half = {kSquare, kSquare, 0.0001},
                                        .pos = {kColumn0 + (2 * (i % kTiles) + 0.5) * kSquare,
                                                kRow0 - (2 * (i / kTiles) + 0.5) * kSquare, kBoardTop + 0.0001}}));
      squares.material = "chess_squares_mat";
      squares_body.geoms.push_back(squares);
    }
    // A body of its own: COLOSSEUM colours the board and its squares apart (RO_Color).
    board.children.push_back(squares_body);
    base.children.push_back(board);

    // The pieces on their squares: static, their origin at their underside's centre.
    for (int k = 0; k < kPieces; ++k) {
      sim::Body b;
      b.name = kPiecesAt[k].name;
      b.pos = Home(k);
      b.geoms = PieceGeoms(b.name, kPiecesAt[k].kind, IsWhite(k));
      sim::Geom& box = b.geoms.back();
      box.contype = sim::contact::kFixture | kPieceSide;
      box.conaffinity = sim::contact::kObject;
      box.mass.reset();
      base.children.push_back(b);
    }

    sim::Body shelf;
    shelf.name = "chess_piece_shelf";
    sim::Geom plank = parts::CollisionOnly(
        parts::Box({.name = "chess_piece_shelf_geom", .half = {0.05, 0.2, 0.01}, .pos = {0, 0, -0.01}}));
    plank.contype = sim::contact::kFixture;
    plank.conaffinity = sim::contact::kObject;
    shelf.geoms.push_back(plank);
    shelf.pos = sim::Vec3(sim::TableGeometry::kCenterX, 0, kShelfTop);
    builder.AddBody(shelf);

    // The free stand-ins, compiled as pawns on the shelf.
    for (int s = 0; s < kMaxDisplaced; ++s) {
      sim::Body c;
      c.name = Slot(s);
      c.pos = ParkedAt(s);
      c.joints.push_back(sim::FreeJoint(c.name + "_free"));
      c.geoms = PieceGeoms(c.name, kPawn, true);
      sim::Geom& box = c.geoms.back();
      box.contype = kPieceSide;
      box.conaffinity = sim::contact::kObject | sim::contact::kRobot | kPieceSide;
      const std::array<sim::Vec3, 4> feet = FeetAt(kKinds[kPawn], 1.0);
      for (int f = 0; f < 4; ++f) {
        c.geoms.push_back(parts::CollisionOnly(parts::Sphere(
            {.name = c.name + "_foot" + std::to_string(f), .radius = kFootRadius, .pos = feet[f], .mass = 1e-6})));
      }
      for (sim::Geom& g : c.geoms) {
        if (g.contype == 0 && g.conaffinity == 0) continue;
        g.solref = kPieceSolref;
        g.solimp = kPieceSolimp;
        g.priority = 1;
      }
      builder.AddBody(c);
      builder.AddGraspable(c.name);
    }
  }

  // The moved pieces in the order drawn; piece choice[name] = stand-in.
  static std::vector<int> Moved(const Episode& e) {
    std::vector<std::pair<int, int>> by_slot;
    for (int k = 0; k < kPieces; ++k) {
      const auto it = e.choice.find(kPiecesAt[k].name);
      if (it != e.choice.end()) by_slot.push_back({it->second, k});
    }
    std::sort(by_slot.begin(), by_slot.end());
    std::vector<int> moved;
    for (const auto& [s, k] : by_slot) moved.push_back(k);
    return moved;
  }
  static std::string PieceBody(const Episode& e, int k) {
    const auto it = e.choice.find(kPiecesAt[k].name);
    return it == e.choice.end() ? kPiecesAt[k].name : Slot(it->second);
  }
  // Piece k's scale (MO_Size scales its static body; its stand-in takes the same).
  static double Scale(const Episode& e, int k) { return e.scene().BodyScale(e.scene().BodyId(kPiecesAt[k].name)); }

  // Shapes stand-in s as piece k, scaled by `scale`, with the look the static piece has this
  // episode (colour, material: the perturbations recolour the static bodies).
  static void ShapeStandIn(Episode& e, int s, int k, double scale) {
    sim::Scene& scene = e.scene();
    const mjModel* m = scene.model();
    const KindShape& ks = kKinds[kPiecesAt[k].kind];
    const std::array<LookPart, 4> look = Look(kPiecesAt[k].kind, IsWhite(k), scale);
    for (int p = 0; p < 4; ++p) {
      const int g = scene.GeomId(Slot(s) + kLookNames[p]);
      const int from = scene.GeomId(std::string(kPiecesAt[k].name) + kLookNames[p]);
      scene.SetGeomSize(g, look[p].size);
      scene.SetGeomLocalPose(g, look[p].pos, sim::Quat::Identity());
      scene.SetGeomMaterial(g, m->geom_matid[from]);
      scene.SetGeomRgba(g, {m->geom_rgba[4 * from], m->geom_rgba[4 * from + 1], m->geom_rgba[4 * from + 2],
                            m->geom_rgba[4 * from + 3]});
    }
    const sim::Vec3 half = 0.5 * scale * sim::Vec3(ks.x, ks.y, ks.z);
    const int box = scene.GeomId(Slot(s) + "_box");
    scene.SetGeomSize(box, half);
    scene.SetGeomLocalPose(box, sim::Vec3(0, 0, half.z()), sim::Quat::Identity());
    const std::array<sim::Vec3, 4> feet = FeetAt(ks, scale);
    for (int f = 0; f < 4; ++f) {
      scene.SetGeomLocalPose(scene.GeomId(Slot(s) + "_foot" + std::to_string(f)), feet[f], sim::Quat::Identity());
    }
    const double mass = ks.mass * scale * scale * scale;
    const sim::Vec3 sq = (2 * half).cwiseProduct(2 * half);
    scene.SetBodyInertial(scene.BodyId(Slot(s)), mass, sim::Vec3(0, 0, half.z()),
                          mass / 12 * sim::Vec3(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()));
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const int n = Displaced(e.variation());
    std::vector<int> pieces(kPieces), squares(16);
    for (int k = 0; k < kPieces; ++k) pieces[k] = k;
    for (int q = 0; q < 16; ++q) squares[q] = q;
    for (int k = 0; k < n; ++k) {
      std::swap(pieces[k], pieces[k + static_cast<int>(rng.Below(static_cast<uint64_t>(kPieces - k)))]);
      std::swap(squares[k], squares[k + static_cast<int>(rng.Below(static_cast<uint64_t>(16 - k)))]);
    }

    const sim::Vec3 robot = e.scene().options().robot_base;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const sim::Vec3 corner = e.ToWorld(sim::Vec3(sx * kBoardHalf, sy * kBoardHalf, 0));
        if ((corner - robot).head<2>().norm() < kBoardFromRobot) {
          throw PlacementError("the board reaches the arm's base");
        }
      }
    }

    const sim::Quat flat = e.ToWorld(sim::Quat::Identity());
    for (int s = 0; s < kMaxDisplaced; ++s) {
      if (s >= n) {
        e.PlaceFree(Slot(s), ParkedAt(s), sim::Quat::Identity());
        continue;
      }
      const int k = pieces[s];
      e.choice[kPiecesAt[k].name] = s;
      const double scale = Scale(e, k);
      e.PlaceStatic(kPiecesAt[k].name, Home(k) - sim::Vec3(0, 0, kUnderTable), sim::Quat::Identity());
      ShapeStandIn(e, s, k, scale);
      const sim::Vec3 at(kDisplacedX0 + (squares[s] % 8) * kDisplacedStep,
                         kDisplacedY0 + (1 + squares[s] / 8) * kDisplacedStep, kBoardTop + parts::kRestGap);
      e.PlaceFree(Slot(s), e.ToWorld(at), flat);
      parts::RequireReach(e, e.ToWorld(at), kMinReach, kMaxReach);
      parts::RequireReach(e, e.ToWorld(Home(k)), kMinReach, kMaxReach);
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    std::vector<ConditionPtr> all = {NothingGrasped()};
    for (int k = 0; k < kPieces; ++k) {
      all.push_back(
          Detected(PieceBody(e, k), Volume{.body = "task_base",
                                           .centre = {kPiecesAt[k].x, kPiecesAt[k].y, kDetectorBottom + kDetectorHalfZ},
                                           .half_extents = {kDetectorHalf, kDetectorHalf, kDetectorHalfZ}}));
    }
    return AllOf(std::move(all));
  }

  // Whether the hand, opening along the base's y (along_y) or x, with its fingertips at `tip`
  // (task base z) and its pads `pad` from the centre (x, y), clears everything standing.
  static bool Clear(const std::vector<Standing>& standing, double x, double y, bool along_y, double tip, double pad) {
    auto overlaps = [&](const Standing& o, double half_u, double half_v) {
      const double hx = along_y ? half_v : half_u, hy = along_y ? half_u : half_v;
      return std::abs(o.x - x) < o.hx + hx && std::abs(o.y - y) < o.hy + hy;
    };
    for (const Standing& o : standing) {
      if (o.top > tip - kClearance && overlaps(o, pad + kFingerThickness, kFingerHalfWidth)) return false;
      if (o.top > tip + kFingerLength - kClearance && overlaps(o, parts::kHandHalfWidth, parts::kHandHalfDepth)) {
        return false;
      }
    }
    return true;
  }

  // The pieces standing (task base frame) with those in `moved` where they are now (`at`).
  static std::vector<Standing> StandingNow(const Episode& e, const std::vector<int>& moved,
                                           const std::vector<sim::Vec3>& at, int except) {
    std::vector<Standing> standing;
    for (int k = 0; k < kPieces; ++k) {
      if (k == except) continue;
      const KindShape& ks = kKinds[kPiecesAt[k].kind];
      const double s = Scale(e, k);
      sim::Vec3 p = Home(k);
      const auto it = std::find(moved.begin(), moved.end(), k);
      if (it != moved.end()) p = at[static_cast<size_t>(it - moved.begin())];
      standing.push_back({p.x(), p.y(), s * ks.x / 2, s * ks.y / 2, p.z() + s * ks.z});
    }
    return standing;
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    std::vector<int> waiting = Moved(e);
    std::vector<int> moved = waiting;
    const sim::Pose base = e.base();
    std::vector<sim::Vec3> at;  // where each moved piece stands, task base frame
    for (int k : moved) {
      at.push_back(base.orientation.inverse() * (e.BodyPose(PieceBody(e, k)).position - base.position));
    }
    std::vector<planner::KeyframeAction> keys;
    while (!waiting.empty()) {
      // The first piece in the order drawn that the open hand can take, and how.
      int k = -1;
      bool grasp_along_y = true;
      double tip_above_underside = 0;
      size_t index = 0;
      for (size_t w = 0; w < waiting.size() && k < 0; ++w) {
        const int candidate = waiting[w];
        index = static_cast<size_t>(std::find(moved.begin(), moved.end(), candidate) - moved.begin());
        const double height = Scale(e, candidate) * kKinds[kPiecesAt[candidate].kind].z;
        const double grip = std::min(kGripBelowTop, 0.5 * height);
        const std::vector<Standing> standing = StandingNow(e, moved, at, candidate);
        for (bool along_y : {true, false}) {
          if (Clear(standing, at[index].x(), at[index].y(), along_y, at[index].z() + height - grip, kOpenPadHalf)) {
            k = candidate, grasp_along_y = along_y, tip_above_underside = height - grip;
            waiting.erase(waiting.begin() + static_cast<std::ptrdiff_t>(w));
            break;
          }
        }
      }
      if (k < 0) throw PlacementError("no moved piece can be grasped");

      // Let go as low as the open hand clears the neighbours, opening along whichever way lets it
      // go lower.
      const sim::Vec3 home = Home(k) + sim::Vec3(-kReleaseOffsetX, 0, 0);
      const std::vector<Standing> standing = StandingNow(e, moved, at, k);
      double release_tip = 1e9;
      bool release_along_y = true;
      for (bool along_y : {true, false}) {
        std::vector<double> tips = {home.z() + tip_above_underside};
        for (const Standing& o : standing) {
          tips.push_back(o.top + kClearance);
          tips.push_back(o.top + kClearance - kFingerLength);
        }
        std::sort(tips.begin(), tips.end());
        for (double tip : tips) {
          if (tip < home.z() + tip_above_underside) continue;
          if (Clear(standing, home.x(), home.y(), along_y, tip, kOpenPadHalf)) {
            if (tip < release_tip - 1e-9) release_tip = tip, release_along_y = along_y;
            break;
          }
        }
      }

      // The hand's yaw at the grasp (its opening along the base's y is the base's yaw), the
      // turn to the release, each half a turn round where that suits the wrist better.
      const sim::Vec3 grasp = e.ToWorld(
          sim::Vec3(at[index].x(), at[index].y(), at[index].z() + tip_above_underside + parts::kToolAboveFingertips));
      const sim::Vec3 release = e.ToWorld(sim::Vec3(home.x(), home.y(), release_tip + parts::kToolAboveFingertips));
      double grasp_yaw = e.base_yaw() + (grasp_along_y ? 0.0 : M_PI / 2);
      if (std::abs(parts::WristEstimate(e, grasp, grasp_yaw + M_PI)) <
          std::abs(parts::WristEstimate(e, grasp, grasp_yaw))) {
        grasp_yaw += M_PI;
      }
      double release_yaw = grasp_yaw + (release_along_y == grasp_along_y ? 0.0 : M_PI / 2);
      if (std::abs(parts::WristEstimate(e, release, release_yaw + M_PI)) <
          std::abs(parts::WristEstimate(e, release, release_yaw))) {
        release_yaw += M_PI;
      }
      const sim::Quat take = TopDownGrasp(parts::WrapAngle(grasp_yaw));
      const sim::Quat put = TopDownGrasp(parts::WrapAngle(release_yaw));
      // Above the release, the carried piece's underside clears the pieces around its square (a
      // scaled king stands 11 cm tall).
      double tallest = 0;
      for (const Standing& o : standing) {
        if (std::abs(o.x - home.x()) < 0.1 && std::abs(o.y - home.y()) < 0.1) tallest = std::max(tallest, o.top);
      }
      const double over_tip = std::max(release_tip + kAboveRelease, tallest + kCarryClearance + tip_above_underside);
      const sim::Vec3 up(0, 0, kAboveGrasp), over(0, 0, over_tip - release_tip);
      keys.push_back(Keyframe(grasp + up, take, true));
      keys.push_back(Keyframe(grasp, take, false, true));
      keys.push_back(Keyframe(grasp + up, take, false, true));
      keys.push_back(Keyframe(release + over, put, false));
      keys.push_back(Keyframe(release, put, true, true));
      keys.push_back(Keyframe(release + over, put, true, true));
      at[index] = Home(k);
    }
    return keys;
  }
};

}  // namespace

std::unique_ptr<Task> Make_setup_chess() { return std::make_unique<SetupChess>(); }

}  // namespace mjbench::tasks
