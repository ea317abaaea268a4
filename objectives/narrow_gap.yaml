# Walk between the two walls of scenes/narrow_gap.yaml (0.5 m apart) without touching them.
prompt: "a person walks forward"
scene: ../scenes/narrow_gap.yaml
length: 120
goals:
  - name: clear_of_walls
    type: obstacle
    capsules: true
    margin: 0.0
  - name: in_the_corridor
    type: region
    joints: all
    frames: {from: 40, to: 100}
    box: {min: [-0.25, null, null], max: [0.25, null, null]}
  - name: through
    type: waypoint
    joint: pelvis
    frame: last
    position: [0.0, null, 4.0]
    tolerance: 0.25
