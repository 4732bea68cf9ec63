<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Fast DDS profile of a run's node processes (run.sh sets FASTRTPS_DEFAULT_PROFILES_FILE to this
     file unless it is set already). One change from Fast DDS's defaults:

     heartbeatPeriod 0.1 s (default 3 s). On Ctrl-C (or at the end of a run) each node waits until its
     reliable readers, the recorder among them, have acknowledged every message it sent
     (usvuav_msgs_py.runtime.run_node). A reader acknowledges on a writer's heartbeat, so with the
     default each node waited up to 3 s: measured 2.0 to 2.5 s a node, the last node gone 3.2 to 3.6 s
     after Ctrl-C; with 0.1 s, 0.5 s and 1.4 s (docs/performance.md, "Ctrl-C"). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="usvuav_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
