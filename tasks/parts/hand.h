// The Panda hand's dimensions that matter when a task places things near a grasp or a push
// (from assets/robots/panda/panda.urdf's collision shapes and the tool point it defines).
#pragma once

namespace mjbench::tasks::parts {

// The hand's collision box: half sizes across (along the fingers' opening, tool y) and along
// the pads (tool x). A top-down hand is 0.2 m wide across its opening.
inline constexpr double kHandHalfWidth = 0.1025;
inline constexpr double kHandHalfDepth = 0.02;
// The hand's underside sits about this far above the tool point of a top-down grasp: anything
// taller than that beside a small object is in the hand's way (see ClearestGraspYaw).
inline constexpr double kHandUndersideAboveTool = 0.06;
// The tool point lies this far above the fingertips (a top-down press with closed fingers goes
// this much lower than the surface it presses).
inline constexpr double kToolAboveFingertips = 0.013;
// Closed fingers' half depth along tool x (a push with the fingers' wide side).
inline constexpr double kClosedFingerHalfDepth = 0.01;
// The widest opening between the pads, metres: an object wider than this cannot be grasped.
inline constexpr double kMaxOpening = 0.08;

}  // namespace mjbench::tasks::parts
