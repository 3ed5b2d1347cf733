#include "perturbations/task_factors.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "perturbations/factors.h"

namespace mjbench::perturbations {
namespace {

// COLOSSEUM's configs for the tasks of its 20 that are registered here, with its targets mapped
// to our body names and its ranges as written (robot-colosseum, colosseum/assets/configs).
std::map<std::string, TaskFactors> ColosseumConfigs() {
  std::map<std::string, TaskFactors> c;

  // close_laptop_lid.yaml: the laptop is manipulated (no receiver): one colour each for its base,
  // its lid and the holder; the holder and the laptop's base by one scale in [0.75, 1]
  // (scale_same), here the holder with the laptop on it (the laptop is the holder's child); two
  // distractors. No texture, friction or mass factor.
  TaskFactors close_laptop_lid;
  close_laptop_lid.mo_color = {{"laptop_base", "laptop_lid", "laptop_holder"}, false};
  close_laptop_lid.mo_size = {{"laptop_holder"}, 0.75, 1.0, true};
  c["close_laptop_lid"] = close_laptop_lid;

  // turn_oven_on.yaml: the oven is manipulated (no receiver): one colour each for its frame,
  // base, door, tray and knobs (here the bodies oven_frame, oven_door, oven_tray and oven_knob);
  // the knob's size in [0.5, 1.5]. No distractor factor (the only task without one), no texture,
  // friction or mass factor.
  TaskFactors turn_oven_on;
  turn_oven_on.mo_color = {{"oven_frame", "oven_door", "oven_tray", "oven_knob"}, false};
  turn_oven_on.mo_size = {{"oven_knob"}, 0.5, 1.5, false};
  turn_oven_on.distractors = 0;
  c["turn_oven_on"] = turn_oven_on;

  // get_ice_from_fridge.yaml: the cup is manipulated, the fridge receives: one colour each for
  // cup_visual and fridge_visual (here the cup and fridge bodies); the cup's texture (plane
  // mapping, uv 0.1); cup and cup_visual scaled by one draw in [0.75, 1.25], fridge_base in
  // [0.75, 1.0] (here the fridge body, its tongue, sensor and nozzle with it); two distractors. The
  // yaml's fridge texture is left out: its index is off in the strategy json, and inside All its
  // target, fridge_visual, is a compound shape, which COLOSSEUM's texture code skips. The strategy
  // json leaves the camera pose's own index off (the only task that does), so it acts only inside
  // All. No friction or mass factor.
  TaskFactors get_ice_from_fridge;
  get_ice_from_fridge.mo_color = {{"cup"}, false};
  get_ice_from_fridge.ro_color = {{"fridge"}, false};
  get_ice_from_fridge.mo_texture = {{"cup"}, false, sim::TextureMapping::kPlane, 0.1};
  get_ice_from_fridge.mo_size = {{"cup"}, 0.75, 1.25, true};
  get_ice_from_fridge.ro_size = {{"fridge"}, 0.75, 1.0, false};
  get_ice_from_fridge.only_in_all = {"Camera_Pose"};
  c["get_ice_from_fridge"] = get_ice_from_fridge;

  // empty_dishwasher.yaml: the dishwasher is manipulated, the plate receives: one colour each for
  // dishwasher_base_visual and dishwasher_door_visual (here the dishwasher and door bodies) and
  // one for the plate's visual; the plate's texture (the receiver's, plane mapping); the dishwasher
  // (here with its door and rack) scaled in [0.8, 1.0], the plate in [0.75, 1.15]; two
  // distractors. The yaml's manipulated texture (plate and door visuals) has its index off in the
  // strategy json, so COLOSSEUM applies it only inside All; there it textures only the plate (the
  // door's visual is a compound shape, which its texture code skips). No friction or mass factor.
  TaskFactors empty_dishwasher;
  empty_dishwasher.mo_color = {{"dishwasher", "dishwasher_door"}, false};
  empty_dishwasher.ro_color = {{"dishwasher_plate"}, false};
  empty_dishwasher.mo_texture = {{"dishwasher_plate"}, false};
  empty_dishwasher.ro_texture = {{"dishwasher_plate"}, false};
  empty_dishwasher.mo_size = {{"dishwasher"}, 0.8, 1.0, false};
  empty_dishwasher.ro_size = {{"dishwasher_plate"}, 0.75, 1.15, false};
  empty_dishwasher.only_in_all = {"MO_Texture"};
  c["empty_dishwasher"] = empty_dishwasher;

  // close_box.yaml: the box is manipulated (no receiver): one colour each for box_base and
  // box_lid; box_base scaled in [0.75, 1.15], here with the lid on it (the lid is its child, as
  // in COLOSSEUM, where box_base is the model that holds the joint and the lid); two distractors.
  // The yaml's texture of box_base and box_lid (plane mapping) has its index off in the strategy
  // json, so COLOSSEUM applies it only inside All; there it textures only the lid (box_base is a
  // compound shape, which its texture code skips). No friction or mass factor.
  TaskFactors close_box;
  close_box.mo_color = {{"box_base", "box_lid"}, false};
  close_box.mo_texture = {{"box_lid"}, false};
  close_box.mo_size = {{"box_base"}, 0.75, 1.15, false};
  close_box.only_in_all = {"MO_Texture"};
  c["close_box"] = close_box;

  // basketball_in_hoop.yaml: the ball is manipulated, the hoop receives: one colour each for the
  // ball and basket_ball_hoop_visual (here the hoop body); the ball's texture (COLOSSEUM's sphere
  // mapping, here cube mapping, the nearest there is) and the hoop's (plane mapping; its index is
  // off in the strategy json, so only inside All); the ball scaled in [0.75, 1.25], the hoop
  // (basket_ball_hoop_respondable) in [0.75, 1.15]; two distractor factors of two objects each.
  // No friction or mass factor.
  TaskFactors basketball_in_hoop;
  basketball_in_hoop.mo_color = {{"ball"}, false};
  basketball_in_hoop.ro_color = {{"basket_ball_hoop"}, false};
  basketball_in_hoop.mo_texture = {{"ball"}, false, sim::TextureMapping::kCube, 1.0};
  basketball_in_hoop.ro_texture = {{"basket_ball_hoop"}, false};
  basketball_in_hoop.mo_size = {{"ball"}, 0.75, 1.25, false};
  basketball_in_hoop.ro_size = {{"basket_ball_hoop"}, 0.75, 1.15, false};
  basketball_in_hoop.distractors = 4;
  basketball_in_hoop.only_in_all = {"RO_Texture"};
  c["basketball_in_hoop"] = basketball_in_hoop;

  // hockey.yaml: the stick is manipulated, the ball receives: one colour each; the ball's texture
  // with COLOSSEUM's sphere mapping at uv 0.1 (here cube mapping, the nearest there is); the
  // stick scaled in [0.95, 1.05], the ball in [0.75, 1.25]; two distractors; the ball's friction
  // in [0.75, 1] and its mass in [0.1, 0.5] kg. No stick texture (its index is off in the strategy
  // json and the yaml has no entry for it).
  TaskFactors hockey;
  hockey.mo_color = {{"hockey_stick"}, false};
  hockey.ro_color = {{"hockey_ball"}, false};
  hockey.ro_texture = {{"hockey_ball"}, false, sim::TextureMapping::kCube, 0.1};
  hockey.mo_size = {{"hockey_stick"}, 0.95, 1.05, false};
  hockey.ro_size = {{"hockey_ball"}, 0.75, 1.25, false};
  hockey.friction = {{"hockey_ball"}, 0.75, 1.0, true};
  hockey.mass = {{"hockey_ball"}, 0.1, 0.5, false};
  c["hockey"] = hockey;

  // insert_onto_square_peg.yaml: the ring is manipulated, the three pillars receive it; colours
  // one draw per object (the pillars' are painted over by the task's set-up, in COLOSSEUM too);
  // the pillars' texture with cube mapping at uv 0.1; the ring's size in [1, 1.5], the pillars'
  // in [0.85, 1.15] by one draw. No ring texture (its index is off in the strategy json), no
  // friction or mass factor (enabled there, but no config entry).
  TaskFactors insert_onto_square_peg;
  insert_onto_square_peg.mo_color = {{"square_ring"}, false};
  insert_onto_square_peg.ro_color = {{"pillar0", "pillar1", "pillar2"}, false};
  insert_onto_square_peg.ro_texture = {{"pillar0", "pillar1", "pillar2"}, false, sim::TextureMapping::kCube, 0.1};
  insert_onto_square_peg.mo_size = {{"square_ring"}, 1.0, 1.5, false};
  insert_onto_square_peg.ro_size = {{"pillar0", "pillar1", "pillar2"}, 0.85, 1.15, true};
  c["insert_onto_square_peg"] = insert_onto_square_peg;

  // meat_on_grill.yaml: the chicken and the steak are manipulated, the grill receives; one colour
  // draw per object; the meats scaled by one draw in [0.65, 1.15] (COLOSSEUM scales only their
  // visual shapes, chicken_visual and steak_visual; here each whole body, so they grasp as they
  // look); no texture, friction or mass factor (their indices off or without a yaml entry).
  TaskFactors meat_on_grill;
  meat_on_grill.mo_color = {{"chicken", "steak"}, false};
  meat_on_grill.ro_color = {{"grill"}, false};
  meat_on_grill.mo_size = {{"chicken", "steak"}, 0.65, 1.15, true};
  c["meat_on_grill"] = meat_on_grill;

  // move_hanger.yaml: the hanger is manipulated, the two racks receive it: one colour for the
  // hanger (clothes_hanger_visual0) and one for each of the six rack shapes (the racks and their
  // legs clothes_rack_sub0-3, bodies of their own here); four distractors, the most of any task.
  // No texture, size, friction or mass factor.
  TaskFactors move_hanger;
  move_hanger.mo_color = {{"clothes_hanger"}, false};
  move_hanger.ro_color = {{"clothes_rack", "clothes_rack0", "clothes_rack_sub0", "clothes_rack_sub1",
                           "clothes_rack_sub2", "clothes_rack_sub3"},
                          false};
  move_hanger.distractors = 4;
  c["move_hanger"] = move_hanger;

  // open_drawer.yaml: the cabinet's colour (frame, legs and the three drawers, one colour each)
  // and the frame's size in [0.75, 1]; no receiver, no texture, friction or mass factor.
  TaskFactors open_drawer;
  open_drawer.mo_color = {{"drawer_frame", "drawer_bottom", "drawer_middle", "drawer_top"}, false};
  open_drawer.mo_size = {{"drawer_frame"}, 0.75, 1.0, false};
  c["open_drawer"] = open_drawer;

  // reach_and_drag.yaml: the stick is the manipulated object, the cube the receiver (it is what
  // the stick drags); textures with cube mapping at uv 0.1; the cube's friction and mass.
  TaskFactors reach_and_drag;
  reach_and_drag.mo_color = {{"stick"}, false};
  reach_and_drag.ro_color = {{"cube"}, false};
  reach_and_drag.mo_texture = {{"stick"}, false, sim::TextureMapping::kCube, 0.1};
  reach_and_drag.ro_texture = {{"cube"}, false, sim::TextureMapping::kCube, 0.1};
  reach_and_drag.mo_size = {{"stick"}, 0.8, 1.1, false};
  reach_and_drag.ro_size = {{"cube"}, 0.5, 1.0, false};
  reach_and_drag.friction = {{"cube"}, 0.75, 1.0, true};
  reach_and_drag.mass = {{"cube"}, 0.5, 2.5, false};
  c["reach_and_drag"] = reach_and_drag;

  // slide_block_to_target.yaml: the block is manipulated (no receiver: the target square is not a
  // target of any factor); its colour and texture (plane mapping), its friction in [0.75, 1] and
  // its mass in [1, 15] kg. No size factor (commented out in the yaml, its index off in the json).
  TaskFactors slide_block_to_target;
  slide_block_to_target.mo_color = {{"block"}, false};
  slide_block_to_target.mo_texture = {{"block"}, false};
  slide_block_to_target.friction = {{"block"}, 0.75, 1.0, true};
  slide_block_to_target.mass = {{"block"}, 1.0, 15.0, false};
  c["slide_block_to_target"] = slide_block_to_target;

  // straighten_rope.yaml: the rope is manipulated (no receiver). Its colour, one draw for all
  // (color_same), and its texture, one draw per target (plane mapping), go to the sixteen middle
  // segments and the two green areas (COLOSSEUM's targets Cylinder1-16, head_target and head_tail);
  // the head and the tail keep theirs. Two distractors. No size factor (its index is off in the
  // strategy json), no friction or mass factor (no yaml entry).
  TaskFactors straighten_rope;
  std::vector<std::string> rope = {"rope_tail_target", "rope_head_target"};
  for (int k = 1; k <= 16; ++k) rope.push_back("rope_segment" + std::to_string(k));
  straighten_rope.mo_color = {rope, true};
  straighten_rope.mo_texture = {rope, false};
  c["straighten_rope"] = straighten_rope;

  // stack_cups.yaml: the three cups are the manipulated objects (no receiver): colour and texture
  // one draw per cup (plane mapping), one scale in [0.75, 1.25] for all three (scale_same); one
  // distractor; no friction or mass factor (its json switches them on, but no yaml entry matches).
  // The task's set-up recolours the cups after MO_Color, as COLOSSEUM's init_episode does.
  TaskFactors stack_cups;
  stack_cups.mo_color = {{"cup1", "cup2", "cup3"}, false};
  stack_cups.mo_texture = {{"cup1", "cup2", "cup3"}, false};
  stack_cups.mo_size = {{"cup1", "cup2", "cup3"}, 0.75, 1.25, true};
  stack_cups.distractors = 1;
  c["stack_cups"] = stack_cups;

  // place_wine_at_rack_location.yaml: the bottle is manipulated, the rack's two levels receive
  // it; the rack's colour (one draw per level) and texture (plane mapping), the bottle's colour;
  // sizes in [0.85, 1.15], the rack's levels by one draw. No bottle texture (its index is off in
  // the strategy json), no friction or mass factor (enabled there, but no config entry).
  TaskFactors place_wine;
  place_wine.mo_color = {{"wine_bottle"}, false};
  place_wine.ro_color = {{"rack_bottom", "rack_top"}, false};
  place_wine.ro_texture = {{"rack_bottom", "rack_top"}, false};
  place_wine.mo_size = {{"wine_bottle"}, 0.85, 1.15, false};
  place_wine.ro_size = {{"rack_bottom", "rack_top"}, 0.85, 1.15, true};
  c["place_wine_at_rack_location"] = place_wine;

  // put_money_in_safe.yaml: the stack (dollar_stack with its two print faces, one body here) is
  // manipulated, the safe and its door receive; one colour for each group; the stack's texture at
  // uv 0.25; the stack's size in [0.5, 1] (the safe's size is off in its json); no friction or
  // mass factor.
  TaskFactors put_money_in_safe;
  put_money_in_safe.mo_color = {{"dollar_stack"}, true};
  put_money_in_safe.ro_color = {{"safe_body", "safe_door"}, true};
  put_money_in_safe.mo_texture = {{"dollar_stack"}, false, sim::TextureMapping::kPlane, 0.25};
  put_money_in_safe.ro_texture = {{"safe_body", "safe_door"}, false};
  put_money_in_safe.mo_size = {{"dollar_stack"}, 0.5, 1.0, true};
  c["put_money_in_safe"] = put_money_in_safe;

  // wipe_desk.yaml: the sponge is manipulated (no receiver): the colour and texture (plane
  // mapping) of sponge_visual, here the sponge's one box; sponge and sponge_visual scaled by one
  // draw in [0.75, 1.25] (here the sponge body, its sensor with it); its friction in [0.75, 1] and
  // its mass in [1, 5] kg; two distractors.
  TaskFactors wipe_desk;
  wipe_desk.mo_color = {{"sponge"}, false};
  wipe_desk.mo_texture = {{"sponge"}, false};
  wipe_desk.mo_size = {{"sponge"}, 0.75, 1.25, true};
  wipe_desk.friction = {{"sponge"}, 0.75, 1.0, true};
  wipe_desk.mass = {{"sponge"}, 1.0, 5.0, false};
  c["wipe_desk"] = wipe_desk;

  // scoop_with_spatula.yaml: the spatula is manipulated, the cube receives: the colour and texture
  // of spatula_visual (plane mapping; here the spatula body) and of the cube (cube mapping, uv
  // 0.1); the spatula scaled in [0.75, 1.25], the cube in [0.75, 1.5]; one distractor in each of
  // two boundaries; one friction draw in [0.75, 1] for both; the cube's mass in [1, 5] kg. The
  // yaml's second mass entry, the spatula's in [0.1, 1] kg, is left out: a task has one mass range
  // here.
  TaskFactors scoop_with_spatula;
  scoop_with_spatula.mo_color = {{"spatula"}, false};
  scoop_with_spatula.ro_color = {{"cube"}, false};
  scoop_with_spatula.mo_texture = {{"spatula"}, false};
  scoop_with_spatula.ro_texture = {{"cube"}, false, sim::TextureMapping::kCube, 0.1};
  scoop_with_spatula.mo_size = {{"spatula"}, 0.75, 1.25, false};
  scoop_with_spatula.ro_size = {{"cube"}, 0.75, 1.5, false};
  scoop_with_spatula.friction = {{"cube", "spatula"}, 0.75, 1.0, true};
  scoop_with_spatula.mass = {{"cube"}, 1.0, 5.0, false};
  c["scoop_with_spatula"] = scoop_with_spatula;

  // setup_chess.yaml: the 32 pieces are manipulated, the board receives: one colour for each
  // piece, the white pieces' texture (plane mapping, uv 0.1), each piece scaled by its own draw in
  // [0.75, 1.25] (here the pieces' bodies on their squares; a moved piece's stand-in takes its
  // piece's colour, texture and scale); one colour each for the board's four shapes (surface,
  // base visual, black and white squares; here the board and its squares, two bodies: the
  // squares take one colour and lose their pattern); two distractors in each of two boundaries.
  // No receiver texture or size, friction or mass factor.
  TaskFactors setup_chess;
  std::vector<std::string> chess_pieces, white_pieces;
  for (const char* colour : {"white", "black"}) {
    for (const char* piece :
         {"king", "kingside_bishop", "kingside_rook", "kingside_knight", "pawn_a", "pawn_b", "pawn_c", "pawn_d",
          "pawn_e", "pawn_f", "pawn_g", "pawn_h", "queen", "queenside_bishop", "queenside_knight", "queenside_rook"}) {
      chess_pieces.push_back(std::string(colour) + "_" + piece);
      if (std::string(colour) == "white") white_pieces.push_back(chess_pieces.back());
    }
  }
  setup_chess.mo_color = {chess_pieces, false};
  setup_chess.ro_color = {{"chess_board_base", "chess_board_squares"}, false};
  setup_chess.mo_texture = {white_pieces, false, sim::TextureMapping::kPlane, 0.1};
  setup_chess.mo_size = {chess_pieces, 0.75, 1.25, false};
  setup_chess.distractors = 4;
  c["setup_chess"] = setup_chess;

  for (auto& [name, f] : c) {
    f.task = name;
    f.from_colosseum = true;
  }
  return c;
}

}  // namespace

TaskFactors FactorsOf(const tasks::Task& task) {
  static const std::map<std::string, TaskFactors> configs = ColosseumConfigs();
  if (auto it = configs.find(task.name()); it != configs.end()) return it->second;

  // A task COLOSSEUM does not cover: its colour, texture and size factors act on the declared
  // objects with COLOSSEUM's code defaults (one draw per object, scale U(0.75, 1.25)); friction
  // and mass act on the manipulated objects, friction in [0.75, 1] as in every COLOSSEUM config
  // that has it. COLOSSEUM's masses are absolute per object (0.1-0.5 kg for a hockey ball, 1-15 kg
  // for a block) with no default to copy, so here the object's own mass is scaled by U(0.5, 2).
  const tasks::ColosseumObjects declared = task.colosseum_objects();
  TaskFactors f;
  f.task = task.name();
  f.mo_color = {declared.manipulated, false};
  f.ro_color = {declared.receivers, false};
  f.mo_texture = {declared.manipulated, false};
  f.ro_texture = {declared.receivers, false};
  f.mo_size = {declared.manipulated, kDefaultScaleRange[0], kDefaultScaleRange[1], false};
  f.ro_size = {declared.receivers, kDefaultScaleRange[0], kDefaultScaleRange[1], false};
  f.friction = {declared.manipulated, kDefaultFrictionRange[0], kDefaultFrictionRange[1], true};
  f.mass = {declared.manipulated, kDefaultRelativeMassRange[0], kDefaultRelativeMassRange[1], false};
  f.mass_relative = true;
  return f;
}

std::vector<std::string> AllSettingFactors(const TaskFactors& f) {
  const std::map<std::string, bool> applies = {
      {"MO_Color", !f.mo_color.bodies.empty()},
      {"RO_Color", !f.ro_color.bodies.empty()},
      {"MO_Texture", !f.mo_texture.bodies.empty()},
      {"RO_Texture", !f.ro_texture.bodies.empty()},
      {"MO_Size", !f.mo_size.bodies.empty()},
      {"RO_Size", !f.ro_size.bodies.empty()},
      {"Light_Color", true},
      {"Table_Color", true},
      {"Table_Texture", true},
      {"Distractor", f.distractors > 0},
      {"Background_Texture", true},
      {"Camera_Pose", f.camera_pose},
      {"Object_Friction", !f.friction.bodies.empty()},
      {"Object_Mass", !f.mass.bodies.empty()},
  };
  std::vector<std::string> out;
  for (const std::string& name : FactorNames()) {
    if (auto it = applies.find(name); it != applies.end() && it->second) out.push_back(name);
  }
  for (const std::string& name : f.only_in_all) {
    if (std::find(out.begin(), out.end(), name) == out.end()) {
      throw std::logic_error("task " + f.task + ": factor " + name +
                             " is marked as applied only inside All but has no targets");
    }
  }
  return out;
}

std::vector<std::string> ApplicableFactors(const TaskFactors& f) {
  std::vector<std::string> out = AllSettingFactors(f);
  std::erase_if(out, [&](const std::string& name) {
    return std::find(f.only_in_all.begin(), f.only_in_all.end(), name) != f.only_in_all.end();
  });
  return out;
}

}  // namespace mjbench::perturbations
