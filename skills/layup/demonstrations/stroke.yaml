# The operator's stroke on the small plate (hybridtree teleop trees/layup.yaml --object small_plate
# --device script --script skills/layup/demonstrations/stroke.yaml --record skills/layup/demonstrations
# --name stroke_0 --task layup): fly over the plate's near edge, hover 10 mm above it, press 2.5 mm
# below the surface (K_z = 6000 N/m: about 15 N), roll 0.16 m along +x, lift to the hover height.
# Twists are fractions of the full deflection, 0.1 m/s (--speed).
segments:
  - {duration_s: 0.5}
  - {duration_s: 1.0, twist: [0.75, -0.3, -1.0, 0, 0, 0]}
  - {duration_s: 0.45, twist: [0.0, 0.0, -1.0, 0, 0, 0]}
  - {duration_s: 0.5}
  - {duration_s: 1.25, twist: [0, 0, -0.1, 0, 0, 0]}
  - {duration_s: 0.3}
  - {duration_s: 2.0, twist: [0.8, 0, 0, 0, 0, 0]}
  - {duration_s: 0.3}
  - {duration_s: 1.25, twist: [0, 0, 0.1, 0, 0, 0]}
  - {duration_s: 0.5}
