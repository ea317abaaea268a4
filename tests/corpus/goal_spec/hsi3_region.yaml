# HSI-3 (ProgMoGen, METHOD.md 6.4): limited space. All 22 joints over all frames inside
# |x| <= 1 m and |z| <= 1 m. Error = mean over joints, frames and the four hinges.
prompt: "a person walks in a circle"
length: 120
goals:
  - name: stay_in_square
    type: region
    joints: all
    frames: all
    box: {min: [-1.0, null, -1.0], max: [1.0, null, 1.0]}
    tolerance: 0.0
