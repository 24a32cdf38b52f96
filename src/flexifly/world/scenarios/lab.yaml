# A wet/maker lab: benches with chemicals, a 3D printer, soldering stations, 4 ceiling cameras.
name: lab
description: Lab of 12 x 8 m with three benches, chemicals, a 3D printer and soldering stations.
ceiling_m: 3.2
start_time: "11:00"
ambient: {temperature_c: 21.5, humidity_pct: 35.0, light_lux: 450.0, pm25_ugm3: 6.0, co2_ppm: 500.0}
rooms:
  - id: lab
    box: [0, 0, 12, 8]
    windows:
      - {wall: north, from_m: 2.0, to_m: 5.0, sill_m: 1.0, head_m: 2.4}
      - {wall: north, from_m: 7.0, to_m: 10.0, sill_m: 1.0, head_m: 2.4}
    doors:
      - {wall: south, from_m: 10.5, to_m: 11.5, sill_m: 0.0, head_m: 2.1}
furniture:
  - {id: bench1, kind: bench, center: [2.5, 2.0], size: [3.0, 0.8]}
  - {id: bench2, kind: bench, center: [2.5, 5.0], size: [3.0, 0.8]}
  - {id: bench3, kind: bench, center: [7.0, 5.0], size: [3.0, 0.8]}
  - {id: stool1, kind: stool, center: [1.8, 1.4]}
  - {id: stool2, kind: stool, center: [3.2, 1.4]}
  - {id: stool3, kind: stool, center: [2.5, 4.4]}
  - {id: stool4, kind: stool, center: [7.0, 4.4]}
  - {id: desk1, kind: desk, center: [10.5, 6.8]}
  - {id: chair1, kind: chair, center: [10.5, 6.15]}
  - {id: pstand1, kind: printer_stand, center: [11.4, 3.5]}
  - {id: cabinet1, kind: cabinet, center: [0.4, 7.5], size: [0.8, 0.5]}
  - {id: shelf1, kind: shelf, center: [5.2, 7.8], size: [1.2, 0.35]}
  - {id: sink1, kind: sink, center: [11.6, 1.0], size: [0.6, 0.8]}
objects:
  - {id: eth1, cls: ethanol_bottle, at: [1.6, 2.1], on: bench1}
  - {id: beaker1, cls: beaker, at: [2.2, 2.0], on: bench1}
  - {id: beaker2, cls: beaker, at: [6.4, 5.1], on: bench3}
  - {id: eth2, cls: ethanol_bottle, at: [7.6, 4.9], on: bench3}
  - {id: bottle1, cls: bottle, at: [3.4, 5.1], on: bench2}
  - {id: solder1, cls: soldering_iron, at: [1.7, 5.0], on: bench2}
  - {id: printer1, cls: 3d_printer, at: [11.4, 3.5], on: pstand1}
  - {id: laptop1, cls: laptop, at: [10.4, 6.8], on: desk1}
  - {id: box1, cls: box, at: [8.1, 5.0], on: bench3}
  - {id: cup1, cls: cup, at: [10.9, 6.7], on: desk1}
sources:
  - {id: printer1_run, kind: 3d_printer, on_object: printer1, z_m: 0.3}
  - {id: solder1_heat, kind: soldering_iron, on_object: solder1}
people:
  - {id: carol, at: [7.0, 4.4], posture: sitting}
station:
  id: station
  at: [9.5, 1.0]
  pad: grooved
  slots: [camera, temp_moisture, light, co2, pm25, alcohol, actuator]
cameras:
  # 6 mounts, 120° lenses (as the office): 4 with 110° left the benches' edges (10 % of the floor) out of view at the
  # drone's 1.0-1.3 m sensing heights
  - {id: cam0, at: [3.0, 1.33, 3.15], hfov_deg: 120}
  - {id: cam1, at: [9.0, 1.33, 3.15], hfov_deg: 120}
  - {id: cam2, at: [3.0, 4.0, 3.15], hfov_deg: 120}
  - {id: cam3, at: [9.0, 4.0, 3.15], hfov_deg: 120}
  - {id: cam4, at: [3.0, 6.67, 3.15], hfov_deg: 120}
  - {id: cam5, at: [9.0, 6.67, 3.15], hfov_deg: 120}
no_fly:
  - {id: printer_zone, box: [10.9, 3.0, 12.0, 4.0], z_m: [0.0, 1.6]}
