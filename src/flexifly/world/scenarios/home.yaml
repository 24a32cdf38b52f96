# An apartment: living room, kitchen, bedroom and hall, one ceiling camera each.
name: home
description: Apartment of 10 x 7 m - living room, kitchen, bedroom and hall - with a ground station in the hall.
ceiling_m: 2.6
start_time: "10:00"
ambient: {temperature_c: 21.0, humidity_pct: 45.0, light_lux: 200.0, pm25_ugm3: 9.0, co2_ppm: 600.0}
rooms:
  - id: living
    box: [0, 0, 6, 4.5]
    windows:
      - {wall: south, from_m: 1.0, to_m: 4.5, sill_m: 0.6, head_m: 2.2}
    doors:
      - {wall: east, from_m: 3.0, to_m: 4.0, sill_m: 0.0, head_m: 2.0}
      - {wall: north, from_m: 4.5, to_m: 5.4, sill_m: 0.0, head_m: 2.0}
  - id: kitchen
    box: [6, 0, 10, 4.5]
    windows:
      - {wall: east, from_m: 1.0, to_m: 3.0, sill_m: 1.0, head_m: 2.1}
    doors:
      - {wall: west, from_m: 3.0, to_m: 4.0, sill_m: 0.0, head_m: 2.0}
  - id: bedroom
    box: [0, 4.5, 6, 7]
    windows:
      - {wall: north, from_m: 1.0, to_m: 3.0, sill_m: 0.9, head_m: 2.1}
    doors:
      - {wall: south, from_m: 4.5, to_m: 5.4, sill_m: 0.0, head_m: 2.0}
  - id: hall
    box: [6, 4.5, 10, 7]
    doors:
      - {wall: south, from_m: 6.5, to_m: 7.5, sill_m: 0.0, head_m: 2.0}
      - {wall: west, from_m: 5.0, to_m: 6.0, sill_m: 0.0, head_m: 2.0}
furniture:
  - {id: sofa1, kind: sofa, center: [2.0, 3.8]}
  - {id: armchair1, kind: armchair, center: [4.6, 2.2]}
  - {id: ctable1, kind: coffee_table, center: [2.0, 2.6]}
  - {id: shelf1, kind: shelf, center: [0.25, 1.8], size: [0.35, 1.2]}
  - {id: table1, kind: table, center: [2.6, 0.9], size: [1.2, 0.8]}
  - {id: chair1, kind: chair, center: [2.1, 0.9]}
  - {id: chair2, kind: chair, center: [3.1, 0.9]}
  - {id: counter1, kind: counter, center: [8.2, 0.3], size: [2.4, 0.6]}
  - {id: stove1, kind: stove, center: [6.6, 0.3]}
  - {id: sink1, kind: sink, center: [9.55, 1.9], size: [0.6, 0.8]}
  - {id: fridge1, kind: fridge, center: [9.6, 4.0], size: [0.7, 0.7]}
  - {id: ktable1, kind: table, center: [8.0, 2.6], size: [1.0, 0.8]}
  - {id: stool1, kind: stool, center: [7.3, 2.6]}
  - {id: stool2, kind: stool, center: [8.7, 2.6]}
  - {id: bed1, kind: bed, center: [1.5, 5.7], size: [2.0, 1.6]}
  - {id: desk1, kind: desk, center: [4.6, 6.6], size: [1.2, 0.6]}
  - {id: chair3, kind: chair, center: [4.6, 6.0]}
  - {id: cabinet1, kind: cabinet, center: [9.5, 6.7], size: [0.8, 0.5]}
objects:
  - {id: remote1, cls: remote, at: [1.8, 2.6], on: ctable1}
  - {id: book1, cls: book, at: [2.3, 2.55], on: ctable1}
  - {id: cup1, cls: cup, at: [2.4, 1.0], on: table1}
  - {id: plant1, cls: plant, at: [5.6, 0.4]}
  - {id: kettle1, cls: kettle, at: [8.6, 0.3], on: counter1}
  - {id: pot1, cls: pot, at: [6.6, 0.3], on: stove1}
  - {id: laptop1, cls: laptop, at: [4.5, 6.6], on: desk1}
  - {id: lamp1, cls: lamp, at: [5.0, 6.7], on: desk1}
  - {id: medicine1, cls: medicine, at: [9.4, 6.7], on: cabinet1}
  - {id: bag1, cls: bag, at: [7.2, 6.5]}
sources:
  - {id: lamp1_light, kind: lamp, on_object: lamp1}
  - {id: plant1_vapour, kind: plant, on_object: plant1}
people:
  - {id: bob, at: [2.0, 3.8], posture: sitting}
station:
  id: station
  at: [8.0, 5.8]
  pad: grooved
  slots: [camera, temp_moisture, light, pm25, alcohol, actuator, actuator]
cameras:
  # 9 mounts, 120° 1280x720 pinhole lenses: under a 2.55 m ceiling one camera per room left half the flat unseen at
  # the drone's 1-1.3 m flight height (it lost localisation and landed away); every room is now covered there
  - {id: cam_living1, at: [1.5, 1.125, 2.55], hfov_deg: 120}
  - {id: cam_living2, at: [4.5, 1.125, 2.55], hfov_deg: 120}
  - {id: cam_living3, at: [1.5, 3.375, 2.55], hfov_deg: 120}
  - {id: cam_living4, at: [4.5, 3.375, 2.55], hfov_deg: 120}
  - {id: cam_kitchen1, at: [8.0, 1.125, 2.55], hfov_deg: 120}
  - {id: cam_kitchen2, at: [8.0, 3.375, 2.55], hfov_deg: 120}
  - {id: cam_bedroom1, at: [1.5, 5.75, 2.55], hfov_deg: 120}
  - {id: cam_bedroom2, at: [4.5, 5.75, 2.55], hfov_deg: 120}
  - {id: cam_hall, at: [8.0, 5.75, 2.55], hfov_deg: 120}
no_fly:
  - {id: bed_zone, box: [0.5, 4.9, 2.5, 6.5], z_m: [0.0, 1.2]}
