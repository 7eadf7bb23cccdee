cmake_minimum_required(VERSION 3.10)
project(snow_nav)

find_package(catkin REQUIRED COMPONENTS roscpp std_msgs sensor_msgs geometry_msgs nav_msgs snow_nav_msgs)
catkin_package(CATKIN_DEPENDS roscpp std_msgs sensor_msgs geometry_msgs nav_msgs snow_nav_msgs)

# ---- Rust nodes: cargo builds the workspace at the repository root (release), and the node
# binaries are copied where rosrun/roslaunch look (devel/lib/snow_nav); the snow_nav CLI goes
# to devel/bin, which devel/setup.bash puts on PATH. Cargo's own target/ stays outside this
# package so that there is exactly one copy of each node under the package path.
get_filename_component(SNOW_NAV_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." REALPATH)
find_program(CARGO cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)
set(RUST_NODES sim_node otsu_node segmentation_node ekf_node navsat_transform_node tracker_node mapper_node explorer_node planner_node teb_node pure_pursuit_node mission_node link_node link_bridge)
set(RUST_OUT "${SNOW_NAV_ROOT}/target/release")
set(NODE_DEST "${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}")
set(BIN_DEST "${CATKIN_DEVEL_PREFIX}/bin")
set(COPY_CMDS "")
foreach(n ${RUST_NODES})
  list(APPEND COPY_CMDS COMMAND ${CMAKE_COMMAND} -E copy_if_different "${RUST_OUT}/${n}" "${NODE_DEST}/${n}")
endforeach()
add_custom_target(snow_nav_rust ALL
  COMMAND ${CMAKE_COMMAND} -E env CARGO_TERM_COLOR=never ${CARGO} build --release --workspace --bins
  COMMAND ${CMAKE_COMMAND} -E make_directory "${NODE_DEST}" "${BIN_DEST}"
  ${COPY_CMDS}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${RUST_OUT}/snow_nav" "${BIN_DEST}/snow_nav"
  WORKING_DIRECTORY "${SNOW_NAV_ROOT}"
  COMMENT "cargo build --release (snow_nav Rust nodes and CLI)"
  VERBATIM)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/sim_rates.test DEPENDENCIES snow_nav_rust)
  add_rostest(test/sim_launch.test DEPENDENCIES snow_nav_rust)
endif()
