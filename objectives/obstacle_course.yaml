# Walk through the obstacle course without touching anything (capsule body), ending 4 m ahead.
prompt: "a person walks forward"
scene: ../scenes/obstacle_course.yaml
length: 160
goals:
  - name: no_collision
    type: obstacle
    capsules: true
    margin: 0.02
    frames: all
  - name: feet_on_floor
    type: ground_contact
  - name: arrive
    type: waypoint
    joint: pelvis
    frame: last
    position: [0.0, null, 4.5]
    tolerance: 0.2
