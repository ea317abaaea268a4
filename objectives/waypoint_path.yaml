# Follow a path: the pelvis passes two waypoints and follows an L-shaped polyline.
prompt: "a person walks forward and turns left"
length: 160
goals:
  - name: path
    type: trajectory
    joint: pelvis
    polyline: [[0, 0], [0, 2.5], [-2.0, 2.5]]
    frames: all
    tolerance: 0.15
  - name: corner
    type: waypoint
    joint: pelvis
    # When the constant-speed path reaches the corner (2.5 of its 4.5 m: frame 88 of 159). At
    # 4.0 s (frame 80) the two goals asked for points 0.24 m apart: no motion could meet both.
    time: 4.4
    position: [0.0, null, 2.5]
    tolerance: 0.2
  - name: left_hand_low
    type: joint_height
    joint: left_wrist
    op: "<="
    value: 1.2
    seconds: {from: 0, to: 7.95}
