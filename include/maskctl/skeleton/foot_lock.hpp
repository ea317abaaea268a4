#pragma once
// Foot locking, the animator's fix for skating feet: where a foot is on the floor and slow, its
// horizontal position is held at one anchor per contact, and the skeleton fit (skeleton_fit.hpp)
// then bends the leg to reach it. This is the step that edits the targets; the fit does the IK.
//
//   contact     the foot joint (toe) below `contact_height` and slower than `contact_speed`
//               horizontally (central difference), for at least `min_frames` frames in a row
//   anchor      the mean horizontal position of the foot over the contact (the smallest edit for
//               a sliding foot); a contact whose foot strays more than `max_shift` from it is left
//               alone
//   edit        toe and ankle move by the same horizontal offset (the foot stays rigid); heights
//               are kept. The knee moves by half the offset (KneeEdit::kHalfShift, what a two-bone
//               leg roughly does with its hip in place), or goes where a two-bone leg puts it, the
//               thigh and shin as long as the network made them on that frame and the leg bent
//               the same way (KneeEdit::kTwoBoneIk: no stretch asked of the fit, but on val it
//               cost FID_g and foot skating for 0.02 cm of residual once the fit's focus ran)
//   ease        between contacts the offset passes from one's exit offset to the next one's entry
//               offset along a smoothstep, through zero when they are more than 2 ramp_frames
//               apart, so the foot leaves and enters a contact at its own speed
//   spread      a Gaussian of `smoothing` frames over the offset spreads each stop over a few
//               frames (a hard stop is an acceleration spike)
// The defaults were chosen on the val split (bench/results/foot_lock.md): generated foot skating
// from 1.50x to 1.07x the capture's, the largest joint acceleration 1.4% up, FID unchanged.
// Entries whose weight is above 1 (a goal pins them, SkeletonFitOptions::weights) are not locked.
#include <string>
#include <vector>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl {

// Where the locked leg's knee target goes.
enum class KneeEdit {
  kHalfShift,  // half the foot's offset (the default)
  kTwoBoneIk,  // the hip-to-ankle triangle solved with the frame's own thigh and shin lengths
};

struct FootLockOptions {
  bool enabled = true;
  double contact_height = 0.05;  // metres above the floor (y = 0); eval::foot_skating_ratio's height
  double contact_speed = 1.5;    // m/s, horizontal
  int min_frames = 2;
  double max_shift = 0.15;  // metres
  int ramp_frames = 4;  // the lock eases in and out over this many frames on either side
  double smoothing = 0.7;  // frames, the Gaussian over the offset that spreads a contact's stop
  float weight = 4;  // the locked toe's and ankle's fit weight inside a contact, x their own
  KneeEdit knee = KneeEdit::kHalfShift;  // chosen on val (bench/results/skeleton_fit_focus_val.md): IK knees cost FID_g and feet for little residual
  std::string Validate() const;  // "" when fine
};

struct FootLockResult {
  JointPositions targets;     // the input with locked feet
  std::vector<float> weights;  // [T*22], the input weights (or 1) with locked entries raised
  int contacts = 0;            // contact segments locked, both feet
  int locked_frames = 0;       // foot-frames inside them
  double max_shift_m = 0;      // the largest horizontal move of a foot
};

// `weights` is empty (all 1) or holds T*22 values.
FootLockResult lock_feet(const JointPositions& joints, const FootLockOptions& options, const std::vector<float>& weights = {});

}  // namespace maskctl
