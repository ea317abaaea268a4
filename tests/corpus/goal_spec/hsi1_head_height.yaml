# HSI-1 (ProgMoGen, METHOD.md 6.4): head height at frames 0, L/2 and L-1.
# The benchmark replaces the three values with ground-truth head heights of held-out clips;
# a sample fails when any of the three errors is >= 0.05 m.
prompt: "a person walks forward"
length: 120
goals:
  - name: head_start
    type: head_height
    op: "="
    value: 1.55
    frames: [first]
    tolerance: 0.05
  - name: head_middle
    type: head_height
    op: "="
    value: 1.45
    frames: [mid]
    tolerance: 0.05
  - name: head_end
    type: head_height
    op: "="
    value: 1.55
    frames: [last]
    tolerance: 0.05
