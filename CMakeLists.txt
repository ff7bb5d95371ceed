cmake_minimum_required(VERSION 3.0.2)
project(mbcbf)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs)

catkin_python_setup()

add_message_files(DIRECTORY msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs)

file(GLOB MBCBF_NODES ${PROJECT_SOURCE_DIR}/nodes/*)
if(MBCBF_NODES)
  catkin_install_python(PROGRAMS ${MBCBF_NODES} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
install(DIRECTORY launch config rviz models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
