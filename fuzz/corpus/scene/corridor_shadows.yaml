name: corridor_shadows
description: >-
  14 m corridor lit by two ceiling lights over a polished tiled floor: a cabinet and a bench
  cast shadows across the floor and the lights are reflected in it (NAVI II-B's shadows and
  reflections)
seed: 5
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 14
    width: 2.4
    height: 2.7
    closed_end: true
    appearance:
      floor: {color: [0.55, 0.5, 0.42], texture: checker, texture_scale: 0.4, gloss: 0.7}
      wall: {color: [0.8, 0.8, 0.74]}
      ceiling: {color: [0.9, 0.9, 0.9]}
  - type: box               # a cabinet against the left wall
    position: [5.5, 0.95, 0]
    size: [0.6, 0.5, 1.8]
    appearance:
      obstacle: {color: [0.35, 0.25, 0.18]}
  - type: box               # a low bench against the right wall
    position: [9.0, -0.95, 0]
    size: [1.2, 0.45, 0.45]
    appearance:
      obstacle: {color: [0.25, 0.3, 0.4]}
lights:
  - position: [4.0, 0.3, 2.65]
    intensity: 1.2
  - position: [10.5, -0.3, 2.65]
    intensity: 1.2
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [13, 0, 0], yaw_deg: 0}
