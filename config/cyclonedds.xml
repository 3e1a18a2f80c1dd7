<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration loaded by cobot-guard itself (dds_create_domain), so the program
  behaves the same whatever CYCLONEDDS_URI says. See docs/topics.md.

  - Loopback only, unicast discovery: the bundled default keeps all traffic on this machine
    (demo, tests, CI). For a real cell, copy this file, name the cell network's interface in
    NetworkInterface, drop Peers, and point the cell's `dds.config` at the copy.
  - Socket receive buffer above the largest point cloud: with reliable delivery a cloud that
    does not fit the kernel buffer is retransmitted and latency spikes to seconds
    (../shared/reference/dependency-pitfalls.md). 8 MiB holds a 1 MiB cloud several times.
    Root may exceed net.core.rmem_max; other users get at most rmem_max (4 MiB was seen here),
    so raise it for them: sysctl -w net.core.rmem_max=8388608.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="8MB" />
    </Internal>
  </Domain>
</CycloneDDS>
