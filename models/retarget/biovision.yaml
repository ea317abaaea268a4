# Retarget map: the Biovision / MotionBuilder layout (Hips, Chest, Chest2, Neck, Head,
# LeftCollar, LeftShoulder, LeftElbow, LeftWrist, LeftHip, LeftKnee, LeftAnkle; often no toes)
# -> SMPL-22. Units are detected from the hip height.
# How the missing joints are filled:
#  - spine1 lies halfway from Hips to Chest; spine3 is Chest2, or Chest where there is none.
#  - The toes (SMPL's foot joint) are 70% of the way from the ankle to its End Site, which these
#    files put at the toe tip: the foot's own direction and length.
name: biovision
units_per_metre: auto
up_axis: auto
notes:
  - "spine1 halfway from Hips to Chest; spine3 is Chest2, or Chest where the file has none"
  - "toes (SMPL's foot joints) 70% of the way from each ankle to its End Site (the rig has no toe joints)"
joints:
  pelvis: Hips
  left_hip: LeftHip
  right_hip: RightHip
  spine1: {between: [Hips, Chest], t: 0.5}
  left_knee: LeftKnee
  right_knee: RightKnee
  spine2: Chest
  left_ankle: LeftAnkle
  right_ankle: RightAnkle
  spine3: [Chest2, Chest]
  left_foot: {between: [LeftAnkle, LeftAnkle_end], t: 0.7}
  right_foot: {between: [RightAnkle, RightAnkle_end], t: 0.7}
  neck: Neck
  left_collar: LeftCollar
  right_collar: RightCollar
  head: Head
  left_shoulder: LeftShoulder
  right_shoulder: RightShoulder
  left_elbow: LeftElbow
  right_elbow: RightElbow
  left_wrist: LeftWrist
  right_wrist: RightWrist
