# The seed's deployment: an office/lab of 10 x 8 m with a kitchenette, watched by ceiling cameras.
name: office
description: Open-plan office and lab, 10 x 8 m, with desks, a meeting table, a sofa corner, a lab bench and a kitchenette.
ceiling_m: 3.0
start_time: "14:00"
ambient: {temperature_c: 22.0, humidity_pct: 38.0, light_lux: 320.0, pm25_ugm3: 7.0, co2_ppm: 480.0}
rooms:
  - id: office
    box: [0, 0, 10, 8]
    windows:
      - {wall: south, from_m: 1.0, to_m: 4.0, sill_m: 0.9, head_m: 2.3}
      - {wall: south, from_m: 6.0, to_m: 9.0, sill_m: 0.9, head_m: 2.3}
      - {wall: west, from_m: 1.5, to_m: 4.5, sill_m: 0.9, head_m: 2.3}
    doors:
      - {wall: west, from_m: 6.2, to_m: 7.2, sill_m: 0.0, head_m: 2.1}
furniture:
  - {id: desk1, kind: desk, center: [1.6, 6.4]}
  - {id: desk2, kind: desk, center: [3.6, 6.4]}
  - {id: desk3, kind: desk, center: [5.6, 6.4]}
  - {id: desk4, kind: desk, center: [1.6, 3.4]}
  - {id: desk5, kind: desk, center: [3.6, 3.4]}
  - {id: desk6, kind: desk, center: [5.6, 3.4]}
  - {id: chair1, kind: chair, center: [1.6, 5.75]}
  - {id: chair2, kind: chair, center: [3.6, 5.75]}
  - {id: chair3, kind: chair, center: [5.6, 5.75]}
  - {id: chair4, kind: chair, center: [1.6, 2.75]}
  - {id: chair5, kind: chair, center: [3.6, 2.75]}
  - {id: chair6, kind: chair, center: [5.6, 2.75]}
  - {id: table1, kind: table, center: [8.3, 5.4]}
  - {id: chair7, kind: chair, center: [7.8, 4.65]}
  - {id: chair8, kind: chair, center: [8.8, 4.65]}
  - {id: sofa1, kind: sofa, center: [8.0, 1.2]}
  - {id: ctable1, kind: coffee_table, center: [8.0, 2.35]}
  - {id: bench1, kind: bench, center: [2.6, 0.55]}
  - {id: shelf1, kind: shelf, center: [9.8, 3.6], size: [0.35, 1.2]}
  - {id: counter1, kind: counter, center: [8.0, 7.7], size: [1.6, 0.6]}
  - {id: sink1, kind: sink, center: [9.4, 7.7], size: [0.8, 0.6]}
  - {id: stove1, kind: stove, center: [6.8, 7.7], size: [0.8, 0.6]}
  - {id: fridge1, kind: fridge, center: [0.45, 7.6], size: [0.7, 0.7]}
objects:
  - {id: laptop1, cls: laptop, at: [1.5, 6.45], on: desk1}
  - {id: monitor2, cls: monitor, at: [3.6, 6.6], on: desk2}
  - {id: monitor3, cls: monitor, at: [5.6, 6.6], on: desk3}
  - {id: laptop5, cls: laptop, at: [3.4, 3.35], on: desk5}
  - {id: monitor6, cls: monitor, at: [5.7, 3.6], on: desk6}
  - {id: book1, cls: book, at: [2.1, 6.3], on: desk1}
  - {id: cup1, cls: cup, at: [4.1, 6.2], on: desk2}
  - {id: cup2, cls: cup, at: [8.6, 5.6], on: table1}
  - {id: book2, cls: book, at: [7.9, 5.3], on: table1}
  - {id: plant1, cls: plant, at: [9.6, 0.4]}
  - {id: kettle1, cls: kettle, at: [8.4, 7.7], on: counter1}
  - {id: pan1, cls: pan, at: [6.8, 7.7], on: stove1}
  - {id: lamp1, cls: lamp, at: [1.1, 6.6], on: desk1}
  - {id: bottle1, cls: bottle, at: [3.0, 0.6], on: bench1}
  - {id: box1, cls: box, at: [2.0, 0.55], on: bench1}
  - {id: soldering1, cls: soldering_iron, at: [3.2, 0.5], on: bench1}
sources:
  - {id: plant1_vapour, kind: plant, on_object: plant1}
people:
  - {id: alice, at: [3.6, 5.75], posture: sitting}
station:
  id: station
  at: [6.4, 0.7]
  pad: grooved
  slots: [camera, temp_moisture, light, co2, pm25, alcohol, actuator, actuator, actuator]
cameras:
  # 6 mounts: with 1280x720 pinhole lenses (no fisheye) the seed's 4 leave gaps at the drone's 1.2-1.5 m flight height
  - {id: cam0, at: [2.5, 1.4, 2.95], hfov_deg: 120}
  - {id: cam1, at: [7.5, 1.4, 2.95], hfov_deg: 120}
  - {id: cam2, at: [2.5, 4.0, 2.95], hfov_deg: 120}
  - {id: cam3, at: [7.5, 4.0, 2.95], hfov_deg: 120}
  - {id: cam4, at: [2.5, 6.6, 2.95], hfov_deg: 120}
  - {id: cam5, at: [7.5, 6.6, 2.95], hfov_deg: 120}
no_fly:
  - {id: shelf_zone, box: [9.4, 2.8, 10.0, 4.4], z_m: [0.0, 2.2]}
  - {id: fridge_zone, box: [0.0, 7.1, 1.0, 8.0], z_m: [0.0, 2.2]}
