# Duck under the low beam of scenes/low_beam.yaml (underside at 1.2 m) and carry on.
prompt: "a person walks forward and ducks under a beam"
scene: ../scenes/low_beam.yaml
length: 120
goals:
  - name: under_the_beam
    type: under_ceiling
    joints: [head, neck, left_shoulder, right_shoulder]
    margin: 0.05
  - name: through
    type: waypoint
    joint: pelvis
    frame: last
    position: [0.0, null, 3.5]
    tolerance: 0.2
