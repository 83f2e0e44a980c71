# Stereo calibration of the simulated camera (sim_hal/render, StereoRig::from_config of
# firmware/config/robot_params.hpp): already rectified, no distortion, so the remap maps
# are the identity. Format parallax-stereo-calib/1, documented in models/README.md.
format: parallax-stereo-calib/1
name: sim-default-320x240
width_px: 320
height_px: 240
# Rectified pinhole shared by both eyes (fx from HFOV 70°: 160 / tan(35°)).
fx_px: 228.50368107873834
fy_px: 228.50368107873834
cx_px: 159.5
cy_px: 119.5
baseline_m: 0.12
mount_height_m: 0.25
mount_pitch_rad: 0.0
# Raw eyes: [fx, fy, cx, cy], plumb-bob [k1, k2, p1, p2, k3], rectifying rotation (row-major).
left_intrinsics_px: [228.50368107873834, 228.50368107873834, 159.5, 119.5]
left_distortion: [0, 0, 0, 0, 0]
left_rectify_rotation: [1, 0, 0, 0, 1, 0, 0, 0, 1]
right_intrinsics_px: [228.50368107873834, 228.50368107873834, 159.5, 119.5]
right_distortion: [0, 0, 0, 0, 0]
right_rectify_rotation: [1, 0, 0, 0, 1, 0, 0, 0, 1]
