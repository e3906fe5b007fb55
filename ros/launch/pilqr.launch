<!-- SPDX-License-Identifier: BSD-3-Clause -->
<!-- pilqr_ros from roslaunch (docs/ros.md):
       ROS_PACKAGE_PATH=build/ros_package roslaunch pilqr pilqr.launch scenario:=$PWD/scenarios/quad_swap.yaml
     The scenario must be an absolute path (roslaunch runs the node in ~/.ros). -->
<launch>
  <arg name="scenario" doc="scenario YAML file (absolute path)"/>
  <arg name="rate" default="20.0" doc="replans per second"/>
  <arg name="odom_timeout" default="0.5" doc="seconds without odometry of an agent before every robot is commanded zero"/>
  <arg name="plan_horizon" default="0" doc="steps per plan (0: the scenario's mpc.horizon_steps, else its horizon)"/>
  <arg name="frame_id" default="world" doc="the frame of odometry, goals and plans"/>
  <arg name="initial_plan" default="true" doc="solve a first plan at rest before the first command"/>
  <arg name="initial_time_budget" default="0.0" doc="seconds the initial plan may take (0: only the iteration caps)"/>
  <arg name="observe" default="" doc="agents observed, not commanded (comma-separated names)"/>
  <arg name="estimate" default="" doc="parameter paths estimated online from the observed agents (';'-separated)"/>
  <arg name="window" default="10" doc="measured states in the estimation window"/>
  <arg name="estimate_prior" default="scenario" doc="the estimation prior's centre: scenario, previous or none"/>
  <arg name="estimate_prior_width" default="" doc="PATH=W[,W...] widths of the estimation prior (';'-separated)"/>
  <arg name="estimate_noise" default="" doc="the residuals' std. dev. the estimation prior is weighed against (empty: 1)"/>
  <arg name="constraint_backoff" default="0.0" doc="m: hard constraints planned this much tighter (noise)"/>
  <arg name="ns" default="/" doc="namespace of the node and of its topics"/>
  <arg name="output" default="screen"/>

  <group ns="$(arg ns)">
    <node pkg="pilqr" type="pilqr_ros" name="pilqr" output="$(arg output)" required="true">
      <param name="scenario" value="$(arg scenario)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="odom_timeout" value="$(arg odom_timeout)"/>
      <param name="plan_horizon" value="$(arg plan_horizon)" if="$(eval arg('plan_horizon') != 0)"/>
      <param name="frame_id" value="$(arg frame_id)"/>
      <param name="initial_plan" value="$(arg initial_plan)"/>
      <param name="initial_time_budget" value="$(arg initial_time_budget)"/>
      <param name="observe" type="str" value="$(arg observe)"/>
      <param name="estimate" type="str" value="$(arg estimate)"/>
      <param name="window" value="$(arg window)"/>
      <param name="estimate_prior" type="str" value="$(arg estimate_prior)"/>
      <param name="estimate_prior_width" type="str" value="$(arg estimate_prior_width)"/>
      <param name="estimate_noise" value="$(arg estimate_noise)" if="$(eval arg('estimate_noise') != '')"/>
      <param name="constraint_backoff" value="$(arg constraint_backoff)"/>
    </node>
  </group>
</launch>
