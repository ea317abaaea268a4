# HSI-2 (ProgMoGen, METHOD.md 6.4): overhead barrier. Head >= 1.5 m at the first and last
# frames, <= 0.5 m at the middle frame, and neither foot below the floor at the middle frame.
prompt: "a person walks forward"
length: 120
goals:
  - name: head_high_at_ends
    type: head_height
    op: ">="
    value: 1.5
    frames: [first, last]
    tolerance: 0.0
  - name: head_low_in_middle
    type: head_height
    op: "<="
    value: 0.5
    frames: [mid]
    tolerance: 0.0
  - name: feet_above_floor
    type: ground_contact
    joints: [left_foot, right_foot]
    frames: [mid]
    tolerance: 0.0
