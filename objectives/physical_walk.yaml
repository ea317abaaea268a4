# A walk whose feet stay planted while they are on the floor, with no limb through another and
# hands that do not whip: the physical goal types of docs/goals.md, no scene needed.
prompt: "a person walks forward"
length: 120
goals:
  - name: planted_feet
    type: foot_skating
  - name: no_self_collision
    type: self_collision
  - name: calm_hands
    type: speed_limit
    joints: [left_wrist, right_wrist]
    value: 4.0
  - name: arrive
    type: waypoint
    joint: pelvis
    frame: last
    position: [0.0, null, 3.0]
    tolerance: 0.2
