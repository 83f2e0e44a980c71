# parallax_add_ros_idl_library(<target> IDL_ROOT <dir> MESSAGES <pkg/msg/Name>...)
#
# A static library of the C types (and Cyclone DDS topic descriptors) that idlc generates
# for ROS 2 messages, at build time: each <IDL_ROOT>/<pkg>/msg/<Name>.idl (rosidl translate's
# output) is first rewritten into its DDS wire form (ros_idl_to_dds.cmake: type
# <pkg>::msg::dds_::<Name>_), then compiled by idlc with final extensibility (plain XCDR1
# structs, as ROS 2 messages are). Headers: #include "<pkg>/msg/<Name>.h". MESSAGES must
# list every message the others include.
set(PARALLAX_ROS_IDL_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/ros_idl_to_dds.cmake)

function(parallax_add_ros_idl_library target)
  cmake_parse_arguments(A "" "IDL_ROOT" "MESSAGES" ${ARGN})
  if(CMAKE_CROSSCOMPILING OR NOT TARGET CycloneDDS::idlc)
    find_program(PARALLAX_IDLC idlc NO_CMAKE_FIND_ROOT_PATH REQUIRED)
    set(idlc ${PARALLAX_IDLC})
  else()
    set(idlc $<TARGET_FILE:CycloneDDS::idlc>)
  endif()
  set(dds_root ${CMAKE_CURRENT_BINARY_DIR}/${target}/idl)
  set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/${target}/gen)

  set(dds_idls "")
  foreach(m IN LISTS A_MESSAGES)
    get_filename_component(dir ${m} DIRECTORY)
    file(MAKE_DIRECTORY ${dds_root}/${dir} ${gen_root}/${dir})
    add_custom_command(
      OUTPUT ${dds_root}/${m}.idl
      COMMAND ${CMAKE_COMMAND} -DIN=${A_IDL_ROOT}/${m}.idl -DOUT=${dds_root}/${m}.idl
              -DNAME=${m} -P ${PARALLAX_ROS_IDL_SCRIPT}
      DEPENDS ${A_IDL_ROOT}/${m}.idl ${PARALLAX_ROS_IDL_SCRIPT}
      COMMENT "ROS 2 IDL -> DDS IDL ${m}" VERBATIM)
    list(APPEND dds_idls ${dds_root}/${m}.idl)
  endforeach()

  set(sources "")
  foreach(m IN LISTS A_MESSAGES)
    get_filename_component(dir ${m} DIRECTORY)
    # Depends on every rewritten file, not only its own: idlc follows the #includes.
    add_custom_command(
      OUTPUT ${gen_root}/${m}.c ${gen_root}/${m}.h
      COMMAND ${idlc} -x final -I ${dds_root} -o ${gen_root}/${dir} ${dds_root}/${m}.idl
      DEPENDS ${dds_idls}
      COMMENT "idlc ${m}" VERBATIM)
    list(APPEND sources ${gen_root}/${m}.c)
  endforeach()

  add_library(${target} STATIC ${sources})
  # Generated C: not ours to lint or to hold to the project's warning flags.
  set_target_properties(${target} PROPERTIES C_CLANG_TIDY "" POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -w)
  target_include_directories(${target} SYSTEM PUBLIC ${gen_root})
  target_link_libraries(${target} PUBLIC CycloneDDS::ddsc)
endfunction()
