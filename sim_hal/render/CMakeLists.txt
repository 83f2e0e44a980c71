# Stereo camera renderer with ground truth (the simulator's camera) and a PNG dump helper.
add_library(parallax_sim_render STATIC
  stereo_rig.cpp
  render_target.cpp
  texture_bank.cpp
  surface_style.cpp
  floor_pattern.cpp
  lighting.cpp
  sensor_noise.cpp
  prepared_scene.cpp
  bearing_cull.cpp
  caster_scratch.cpp
  column_caster.cpp
  column_visibility.cpp
  column_shading.cpp
  transpose.cpp
  pixel_caster.cpp
  stereo_renderer.cpp
  frame_dump.cpp)
target_link_libraries(parallax_sim_render PUBLIC parallax_sim_world parallax_config Eigen3::Eigen
                      PRIVATE ${OpenCV_LIBS})
