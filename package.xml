<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sun_sensor_ros</name>
  <version>0.1.0</version>
  <description>
    Sun-sensor decoding for spacecraft attitude determination: the HORYU-IV quadrant-photodiode
    pinhole sensor and the DESCENT 5-slit digital array sensor, with physics simulators,
    calibration from measurements and sim-to-real gap diagnosis.
  </description>
  <maintainer email="maintainers@sun-sensor-ros.org">sun_sensor_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <!-- the launch file -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- keys of rosdep/sun_sensor_ros.yaml (a rosdep source to add first: docs/nodes.md) -->
  <exec_depend>python3-numba-pip</exec_depend>
  <!-- only the tools (calibration, gap diagnosis, bag tool, fleet, plots); the nodes import
       none of these (test/nodes/test_node_imports.py; setup.py's 'tools' extra) -->
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-backports-zstd-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>std_msgs</test_depend>
  <!-- make docs, and the test that builds the API reference -->
  <test_depend>python3-sphinx</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
