# Retarget map: SMPL / SMPL-X body joints as exporters name them (Pelvis, L_Hip, R_Hip, Spine1,
# L_Knee, ..., L_Wrist) -> SMPL-22, one to one. Units are detected from the hip height.
name: smpl
units_per_metre: auto
up_axis: auto
joints:
  pelvis: Pelvis
  left_hip: L_Hip
  right_hip: R_Hip
  spine1: Spine1
  left_knee: L_Knee
  right_knee: R_Knee
  spine2: Spine2
  left_ankle: L_Ankle
  right_ankle: R_Ankle
  spine3: Spine3
  left_foot: L_Foot
  right_foot: R_Foot
  neck: Neck
  left_collar: L_Collar
  right_collar: R_Collar
  head: Head
  left_shoulder: L_Shoulder
  right_shoulder: R_Shoulder
  left_elbow: L_Elbow
  right_elbow: R_Elbow
  left_wrist: L_Wrist
  right_wrist: R_Wrist
