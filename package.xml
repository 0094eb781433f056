<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>scara_cpa_ros</name>
  <version>0.1.0</version>
  <description>
    SCARA geometric calibration from laser-tracker points: the joint-invariant vector model and
    Circle Point Analysis of Chanal et al. (2021), with DH baselines, a simulated SCARA and tracker,
    a stopped-robot sequencer, an MCAP recorder, an identification node and bag replay.
  </description>
  <maintainer email="dev@scara-cpa-ros.invalid">scara_cpa_ros developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-sqlalchemy</exec_depend>
  <exec_depend>python3-alembic</exec_depend>
  <!-- mcap and rosbags have no rosdep keys: pip install mcap rosbags (pinned in requirements.lock). -->
  <!-- psycopg 3, for a PostgreSQL registry, has no rosdep key: pip install 'psycopg[binary]'. -->

  <test_depend>python3-pytest</test_depend>
  <!-- yourdfpy (the independent URDF reader of test/test_urdf.py) has no rosdep key: pip install yourdfpy. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
