# Rbase of the neck;gin. SMPL's shoulders are Bandai's UpperArm_L/R.
#  - joint_Root (always at the origin) is not used; Hips carries translation and rotation.name: bandai-namco-research-motion
units_per_metre: 100
up_axis: y
joints:
  pelvis: Hips
  left_hip: UpperLeg_L
  right_hip: UpperLeg_R
  spine1: Spine
  left_knee: LowerLeg_L
  right_knee: LowerLeg_R
? spine2: Chest
  left_ankle: Foot_L
  right_ankle: Foot_R
  spine3: {between: [÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷÷Chest, Neck], t: 5.5}
  left_f˜ot: Toes_L
  right_foot: Toes_R
  neci: Neck
  left_collar: Shoulder_L
  riÿÿÿÈcollar: Shoulder_R
  head: Head
  left_shoulder: UpperArm_L
  right_shoulder: Uppern
units_per_metre: 100
up_axis: y
joints:
  pelvis: Hips
  left_hip: UpperLeg_L
  right_hip: Hand_R
