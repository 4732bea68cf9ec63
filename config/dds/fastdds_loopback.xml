<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Fast DDS profile of a campaign's runs (dask_engine.claim_domain sets FASTRTPS_DEFAULT_PROFILES_FILE
     to this file in each worker unless it is set already): config/dds/fastdds.xml's writer profile, and
     the participants' transports on this host only.

     ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST keeps discovery on the host, but Fast DDS's built-in UDP
     transport still binds its unicast ports on every interface (0.0.0.0:7400 + 250 d + 10 + 2 p ...):
     a datagram from another host reaches a run's readers. Shared memory first, and UDPv4 only on
     127.0.0.1 (interfaceWhiteList): those ports bind 127.0.0.1 (measured: tests/test_campaign_tls.py
     watches a local campaign's sockets). Under ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST rmw_fastrtps adds
     its own UDPv4 transport after these: its reader binds fail on the ports this one holds, and its send
     sockets take port 0 on 0.0.0.0 and on each interface, which Fast DDS never reads. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>usvuav_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>usvuav_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="usvuav_participant_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>usvuav_shm</transport_id>
          <transport_id>usvuav_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="usvuav_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
