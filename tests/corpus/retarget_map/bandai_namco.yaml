# Retarget map: Bandai Namco Research Motion skeleton (22 joints, cm, Y up) -> SMPL-22.
# Choices where SMPL has no exact twin:
#  - spine3: the midpoint of Chest and Neck. Bandai's Chest sits at SMPL spine2 height and its
#    Neck at the base of the neck; SMPL's spine3 lies between them.
#  - collars: Bandai's Shoulder_L/R, which start at the neck base just off the midline, where
#    SMPL's collars begin. SMPL's shoulders are Bandai's UpperArm_L/R.
#  - joint_Root (always at the origin) is not used; Hips carries translation and rotation.
name: bandai-namco-research-motion
units_per_metre: 100
up_axis: y
joints:
  pelvis: Hips
  left_hip: UpperLeg_L
  right_hip: UpperLeg_R
  spine1: Spine
  left_knee: LowerLeg_L
  right_knee: LowerLeg_R
  spine2: Chest
  left_ankle: Foot_L
  right_ankle: Foot_R
  spine3: {between: [Chest, Neck], t: 0.5}
  left_foot: Toes_L
  right_foot: Toes_R
  neck: Neck
  left_collar: Shoulder_L
  right_collar: Shoulder_R
  head: Head
  left_shoulder: UpperArm_L
  right_shoulder: UpperArm_R
  left_elbow: LowerArm_L
  right_elbow: LowerArm_R
  left_wrist: Hand_L
  right_wrist: Hand_R
