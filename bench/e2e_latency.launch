<launch>
  <!-- bench/bench_e2e_latency.py: the robot side with command echoes, the simulated iiwa on a
       free port. The bench publishes /HapticDev/pose itself unless with_omni is true. -->
  <arg name="with_omni" default="false"/>
  <node name="sim_iiwa" pkg="kuka" type="sim_iiwa.py" required="true">
    <param name="port" value="0"/>
    <param name="publish_commands" value="true"/>
  </node>
  <node name="kuka_test" pkg="kuka" type="kuka_test.py" required="true">
    <param name="port_param" value="/sim_iiwa/bound_port"/>
    <param name="publish_commands" value="true"/>
  </node>
  <node name="listener" pkg="kuka" type="listener.py" required="true"/>
  <node if="$(arg with_omni)" name="omni_node" pkg="omni" type="omni_node.py" required="true"/>
</launch>
