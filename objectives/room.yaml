# In the furnished room: walk from the middle of the room, clear of the table, to the shelf without
# touching furniture, stay inside the walls, and reach the shelf.
prompt: "a person walks forward and turns left"
scene: ../scenes/room.yaml
length: 160
goals:
  - name: no_collision
    type: obstacle
    capsules: true
    margin: 0.02
  - name: inside_walls
    type: region
    box: {min: [-2.8, null, -2.8], max: [2.8, null, 2.8]}
  - name: at_shelf
    type: waypoint
    joint: pelvis
    frame: last
    position: [-2.0, null, -1.5]
    tolerance: 0.3
