length: 40
goals:
  - type: region
    polygon: [[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]
  - type: waypoint
    frame: -1
    position: [0, null, 2]
