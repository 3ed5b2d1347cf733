// The wall socket and the charger that RLBench's unplug_charger and plug_charger_in_power_supply share: their scene
// files hold the same wall, socket plate, hole tubes and charger (the plate stands 2 mm nearer the robot in
// plug_charger_in_power_supply's file, the tubes do not move).
//
// In the task base's frame (the robot at -x, looking along +x): the wall (`task_wall`, 0.4 x 0.4 m, its face at x =
// 0.142) stands on the table facing the robot; the socket plate (`plug`, 0.148 m square, 18 mm thick) hangs on it
// centred at (y -0.0218, z 0.2173); two hole tubes (`hole0`, `hole1`; the unplug file's hole1 and hole2) run 5 cm from
// their mouths at x = 0.123 along +x, their axes at y = -0.034 and -0.0089, z = 0.219, each a square channel 7.5 mm
// across inside. The charger's two 7 mm square prongs fit them with 0.25 mm of clearance on every side, and 25 mm apart
// they meet channels 25.03 mm apart.
//
// The charger is a body in the file's shape frame: its prongs stand out along -z, its 25 mm thickness is its x, the
// prongs lie side by side along y (at y = -0.012 and +0.013). Plugged in, its z points along the base's -x and its x
// up.
//
// What differs from the files, and why:
// - The wall and the plate are not respondable in the files (the prongs' tips pass the wall's face into the tubes
//   behind it): here they stop the robot (the hand in the physics, every link in the planner) and nothing else.
// - The grey 1 cm discs that mark the holes on the plate's face are centred on the channels (the files' `hole_visual`
//   discs sit 3 mm to +y of them, on the tubes' mouths, inside the plug file's plate).
// - The tubes' walls are 3 mm thick (the files': 0.5 mm), reaching out from the same inner faces: a prong pressed
//   against a wall meets a solid rather than a sheet a 2 ms step could cross. The walls' outsides lie inside the plate
//   and the wall.
// - The charger collides as the file's four boxes, trimmed where they overlap (overlapping boxes double MuJoCo's
//   contacts): the body (25 x 50 x 50 mm), the neck (20 x 40 mm, standing 18 mm out of the body) and the prongs (26 mm
//   out of the neck). It weighs the file's 7 g, and is seen as those boxes (the file's look is a 23,000-vertex mesh),
//   black, with metal prongs.
// - Its contacts are stiff and rule every pair it is in (solref 0.004 1, solimp 0.99 0.99 0.001, priority 1; 0.004 s is
//   the stiffest time constant MuJoCo allows at the 2 ms step), chosen by measurement over the two experts' 25 test
//   episodes: with MuJoCo's defaults the fingers' squeeze sank the pads 6 mm into this light body and the prongs went
//   up to 0.8 mm into the tubes' walls; with these the experts' prongs go at most 0.26 mm into them in the test
//   episodes (0.86 mm in the training ones); an impedance of 0.999 on all its geoms left 1.4 mm (MuJoCo 2.2's solver,
//   50 iterations) and the plug expert solved 7 of 25.
// - What those contacts do not stop: MuJoCo's contact stiffness scales with the bodies' masses, and the arm's servos
//   push a blocked charger with up to 145 N (measured), 2,000 times its weight. Then a prong sinks up to 1.6 mm into a
//   tube's end face and the charger gives up to 12 mm in the grasp's weld, so that in one test episode the prongs still
//   went in when aimed 1, 2 or 3 mm above the holes or 3 mm to one side (3 mm below or to the other side they stopped
//   on the mouths). An impedance of 0.9999 on the prongs alone stops most of that but jams the experts' own insertions
//   and pulls (23 of 25 each); the file's visual's 56 g (a real charger's weight) stops it too, but the grasp then
//   turns the charger 0.2 degrees on the table and the plug expert solved 20 of 25. Kept: the file's 7 g and the
//   settings above.
// - It rests on two hidden capsules along the edges of the side it lies on in plug_charger_in_power_supply (its +y),
//   0.3 mm past that side: lying flush on the table with the stiff contacts, its body's box got MuJoCo 2.2's metre-deep
//   box-box contacts and was launched (1 of the first 8 test seeds, 0.28 s after it came to rest).
#pragma once

#include <string>

#include "sim/mjcf.h"
#include "tasks/conditions.h"

namespace mjbench::tasks::parts {

// The socket's plate sits with its centre this far along the base's x in each file.
inline constexpr double kUnplugPlateX = 0.13205;
inline constexpr double kPlugPlateX = 0.13005;

// The hole tubes, in the task base's frame: axes along +x from the mouth.
inline constexpr double kHoleMouthX = 0.12303;
inline constexpr double kHoleDepth = 0.05;
inline constexpr double kHoleY[2] = {-0.03397, -0.00894};
inline constexpr double kHoleZ = 0.21902;
// Half the channel's width inside (the file's walls' inner faces) and a prong's half width.
inline constexpr double kHoleHalfInside = 0.00375;
inline constexpr double kProngHalf = 0.0035;

// The charger's parts in its own frame (the file's shape frame; see the top comment).
inline constexpr double kProngY[2] = {-0.012, 0.013};
inline constexpr double kProngTipZ = -0.047;   // the prongs' tips
inline constexpr double kNeckFrontZ = -0.021;  // the front of the neck the prongs stand out of
inline constexpr double kBodyBackZ = 0.047;    // the back of the charger
inline constexpr double kBodyHalfX = 0.0125;   // half the charger's thickness
inline constexpr double kBodyHalfY = 0.025;    // half its width across the prongs
// How far the hidden capsules it lies on reach past its +y side.
inline constexpr double kFootBelow = 0.0003;
// The plugged-in charger's origin in the base's frame (the unplug file's charger): its neck 0.7 mm
// short of the tubes' mouths, its prongs' tips 25.3 mm inside.
inline const sim::Vec3 kPluggedChargerAt(0.10137, -0.02201, 0.21898);

// The charger's orientation, in the task base's frame, when plugged in: z along -x, x up.
sim::Quat PluggedChargerOrientation();

// Adds the wall, the socket plate and the hole tubes to the task base; `plate_x` is the plate's
// centre along the base's x (kUnplugPlateX or kPlugPlateX).
void AddWallSocket(sim::Body& base, double plate_x);

// The charger: a free body named "charger". With `prong_detectors`, two bodies fixed to it,
// "detector1" and "detector2", carry the 1 cm spheres plug_charger_in_power_supply's file has on
// the prongs, 13.7 mm back from their tips; like the file's, they touch nothing.
sim::Body Charger(bool prong_detectors);

// plug_charger_in_power_supply's hole sensors (sensor1 on hole0, sensor2 on hole1): the file's 1 cm
// cubes, fixed to the task base, reaching from 2 mm before the mouths to 8 mm inside.
Volume HoleSensor(int hole);

}  // namespace mjbench::tasks::parts
