# Retarget map: Mixamo rigs (Adobe's auto-rigger; "mixamorig:Hips" or any namespace prefix, or
# none) -> SMPL-22. Fingers, eyes and the *_End sites are not used. Mixamo BVH come in
# centimetres from most tools and in metres from some: units are detected from the hip height.
# Choices: spine1..spine3 are Spine, Spine1, Spine2; the collars are Left/RightShoulder; SMPL's
# shoulders are Left/RightArm; the foot joint is the toe base.
name: mixamo
units_per_metre: auto
up_axis: auto
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: Spine
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: Spine1
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: Spine2
  left_foot: LeftToeBase
  right_foot: RightToeBase
  neck: Neck
  left_collar: LeftShoulder
  right_collar: RightShoulder
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
