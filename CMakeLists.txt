cmake_minimum_required(VERSION 3.10)
project(lidar_tracking)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(CATKIN_DEPS
  roscpp nodelet nodelet_topic_tools pluginlib pcl_ros pcl_conversions cv_bridge image_transport
  std_msgs sensor_msgs geometry_msgs nav_msgs visualization_msgs diagnostic_msgs diagnostic_updater
  dynamic_reconfigure tf2 tf2_ros tf2_eigen tf2_geometry_msgs tf2_sensor_msgs rosbag)

find_package(catkin REQUIRED COMPONENTS ${CATKIN_DEPS} message_generation)
find_package(PCL REQUIRED COMPONENTS common kdtree search segmentation sample_consensus filters)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
find_package(yaml-cpp REQUIRED)  # map_server-style map files for the ROI stage

add_message_files(FILES
  DetectedObject.msg DetectedObjectArray.msg GroundGrid.msg TrackedObject.msg TrackedObjectArray.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

# dynamic_reconfigure: every cfg/*.cfg becomes a <Name>Config.h
file(GLOB LT_CFG_FILES RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS cfg/*.cfg)
if(LT_CFG_FILES)
  generate_dynamic_reconfigure_options(${LT_CFG_FILES})
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES lidar_tracking_core lidar_tracking_sim lidar_tracking_ros lidar_tracking_nodelets
  CATKIN_DEPENDS ${CATKIN_DEPS} message_runtime
  DEPENDS EIGEN3 PCL OpenCV)

include_directories(include ${catkin_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR}
  ${OpenCV_INCLUDE_DIRS})
add_definitions(${PCL_DEFINITIONS})

# --- ROS-free algorithm core: PCL / Eigen / OpenCV types only, no NodeHandle -----------------
file(GLOB LT_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
add_library(lidar_tracking_core ${LT_CORE_SOURCES})
target_link_libraries(lidar_tracking_core ${PCL_LIBRARIES} ${OpenCV_LIBRARIES} ${YAML_CPP_LIBRARIES})

# --- ROS-free scenario simulator (ray casting world) -----------------------------------------
file(GLOB LT_SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
add_library(lidar_tracking_sim ${LT_SIM_SOURCES})
target_link_libraries(lidar_tracking_sim ${OpenCV_LIBRARIES})

# --- Conversions between ROS messages and core types (no NodeHandle) ------------------------
file(GLOB LT_ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
add_library(lidar_tracking_ros ${LT_ROS_SOURCES})
add_dependencies(lidar_tracking_ros ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(lidar_tracking_ros lidar_tracking_sim lidar_tracking_core ${catkin_LIBRARIES})

# --- Thin nodelets, one per stage --------------------------------------------------------------
file(GLOB LT_NODELET_SOURCES CONFIGURE_DEPENDS src/nodelets/*.cpp)
add_library(lidar_tracking_nodelets ${LT_NODELET_SOURCES})
add_dependencies(lidar_tracking_nodelets ${PROJECT_NAME}_generate_messages_cpp)
if(LT_CFG_FILES)
  add_dependencies(lidar_tracking_nodelets ${PROJECT_NAME}_gencfg)
endif()
target_link_libraries(lidar_tracking_nodelets lidar_tracking_ros lidar_tracking_core ${catkin_LIBRARIES})

# --- Command-line tools: every src/tools/<name>.cpp is an executable <name> -----------------
file(GLOB LT_TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)
foreach(src ${LT_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
  target_link_libraries(${name} lidar_tracking_sim lidar_tracking_ros lidar_tracking_core
    ${catkin_LIBRARIES} ${PCL_LIBRARIES} ${OpenCV_LIBRARIES})
endforeach()

install(TARGETS lidar_tracking_core lidar_tracking_sim lidar_tracking_ros lidar_tracking_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- Tests ---------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # every test/unit/test_<name>.cpp is one gtest binary
  file(GLOB LT_UNIT_TESTS CONFIGURE_DEPENDS test/unit/test_*.cpp)
  foreach(src ${LT_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    if(TARGET ${name})
      add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
      # tests define no main(): gtest_main provides it
      target_link_libraries(${name} gtest_main lidar_tracking_sim lidar_tracking_ros lidar_tracking_core
        ${catkin_LIBRARIES} ${PCL_LIBRARIES} ${OpenCV_LIBRARIES})
    endif()
  endforeach()
  # every test/rostest/*.test is one rostest
  file(GLOB LT_ROSTESTS RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS test/rostest/*.test)
  foreach(t ${LT_ROSTESTS})
    add_rostest(${t})
  endforeach()
  roslaunch_add_file_check(launch USE_TEST_DEPENDENCIES IGNORE_UNSET_ARGS)
endif()
