# Retarget map: the CMU Graphics Lab mocap database's BVH conversions (Hips, LHipJoint,
# LeftUpLeg, LowerBack, Spine, Spine1, Neck, Neck1, Head, ...) -> SMPL-22. Their unit is the
# ASF's (1/0.45 inch, about 5.6 cm) in the common conversions and centimetres in others: units
# are detected from the hip height.
# Choices: LHipJoint/RHipJoint (at the pelvis) are not used, the hips are Left/RightUpLeg;
# LowerBack sits on the pelvis, so spine1 is Spine, spine2 halfway to Spine1, spine3 Spine1.
name: cmu
units_per_metre: auto
up_axis: auto
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: Spine
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: {between: [Spine, Spine1], t: 0.5}
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: Spine1
  left_foot: LeftToeBase
  right_foot: RightToeBase
  neck: Neck1
  left_collar: LeftShoulder
  right_collar: RightShoulder
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
