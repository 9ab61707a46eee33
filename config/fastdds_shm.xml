<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile for the camera stream (1024x1024 mono8 = 1 MiB per frame at 112 fps).
  The default shared-memory segment (512 KiB) cannot hold one image, so frames fall back to UDP
  and are lost under best effort (docs/vision.md, shared notes: 31 % lost). A 16 MiB segment
  carries ~15 frames in flight. Discovery and small messages keep a UDPv4 transport restricted
  to the loopback interface. Used by every node through FASTRTPS_DEFAULT_PROFILES_FILE (set by
  shoe_floor_ros.ros.fastdds_profile.ensure_profile() before rclpy.init when not already set).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>shm_16mib</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>512</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="shoe_floor_shm_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>shm_16mib</transport_id>
          <transport_id>udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
