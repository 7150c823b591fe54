<root BTCPP_format="4">
    <TreeNodesModel>
        <Action ID="ApproachTrolley">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: unknown_trolley | trolley_gone | no_room_behind | no_path | goal_blocked | start_blocked | safety_stop | following_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a trolley target</input_port>
            <MetadataFields>
                <Metadata description="coarse-to-fine: the pre-grasp pose, then straight to the handle"/>
            </MetadataFields>
        </Action>
        <Action ID="BackUp">
            <input_port name="clearance" type="double" default="0.05">[m] kept behind the body while reversing</input_port>
            <input_port name="distance" type="double" default="1.0">[m] how far to reverse</input_port>
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_room | following_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <MetadataFields>
                <Metadata description="reverse in a straight line, as far as there is room"/>
            </MetadataFields>
        </Action>
        <Action ID="ClearMapAround">
            <output_port name="cleared" type="int">map cells cleared</output_port>
            <input_port name="radius" type="double" default="3.0">[m] around the robot's rear axle</input_port>
            <MetadataFields>
                <Metadata description="recovery: forget what the map holds near the robot and the newest scan sees through"/>
            </MetadataFields>
        </Action>
        <Action ID="ComputePathToPose">
            <input_port name="any_heading" type="bool" default="false">the path may end with any heading (a place to look from)</input_port>
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_path | goal_blocked | start_blocked (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="goal" type="trolleybot::Pose2">the pose: "x;y;yaw" or a blackboard entry ({goal}, {dock})</input_port>
            <output_port name="path" type="trolleybot::skills::PlannedPath">the path, for FollowPath</output_port>
            <MetadataFields>
                <Metadata description="plan (Hybrid A*) from the robot to a pose; the path for FollowPath"/>
            </MetadataFields>
        </Action>
        <Action ID="ComputeViewpoint">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_viewpoint (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a frontier or proposal target</input_port>
            <output_port name="viewpoint" type="trolleybot::Pose2">the pose to look from (for NavigateToPose)</output_port>
            <MetadataFields>
                <Metadata description="a pose to look at a frontier or proposal from (for NavigateToPose)"/>
            </MetadataFields>
        </Action>
        <Action ID="DriveOnHeading">
            <input_port name="clearance" type="double" default="0.05">[m] kept ahead of the body while driving</input_port>
            <input_port name="distance" type="double" default="1.0">[m] how far to drive</input_port>
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_room | following_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <MetadataFields>
                <Metadata description="drive forwards in a straight line, as far as there is room"/>
            </MetadataFields>
        </Action>
        <Condition ID="ExplorationComplete">
            <MetadataFields>
                <Metadata description="no open frontier, pending proposal or confirmed trolley is left"/>
            </MetadataFields>
        </Condition>
        <Action ID="FollowPath">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: path_blocked | safety_stop | following_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="path" type="trolleybot::skills::PlannedPath" default="{path}">from ComputePathToPose</input_port>
            <MetadataFields>
                <Metadata description="follow (NMPC) the path from ComputePathToPose; a new path while following replaces it"/>
            </MetadataFields>
        </Action>
        <Action ID="GiveUpTarget">
            <input_port name="reason" type="std::string" default="given up by the tree">for the events</input_port>
            <input_port name="retry_later" type="bool" default="true">a frontier may come back once when nothing else is left (selection.frontier_retries)</input_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a frontier or proposal target</input_port>
            <MetadataFields>
                <Metadata description="the selection skips this frontier or proposal from now on"/>
            </MetadataFields>
        </Action>
        <Action ID="Grasp">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: unknown_trolley | grasp_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">the trolley to take</input_port>
            <MetadataFields>
                <Metadata description="take the trolley&apos;s handle (the gripper: start, poll, cancel)"/>
            </MetadataFields>
        </Action>
        <Action ID="InspectProposal">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_path | goal_blocked | start_blocked | safety_stop | following_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="give_up_after" type="int" default="2">failed drives to its viewpoint before the proposal is put off (selection.defer_time), or rejected when its selection.max_deferrals are used up</input_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a proposal target</input_port>
            <MetadataFields>
                <Metadata description="drive to the proposal&apos;s viewpoint and look; two looks without a trolley reject it"/>
            </MetadataFields>
        </Action>
        <Condition ID="IsHolding">
            <MetadataFields>
                <Metadata description="a trolley is in the gripper"/>
            </MetadataFields>
        </Condition>
        <Condition ID="IsStuck">
            <input_port name="duration" type="double" default="180">[s] no progress this long is stuck</input_port>
            <input_port name="radius" type="double" default="0.3">[m] moving less than this from here is no progress</input_port>
            <MetadataFields>
                <Metadata description="the robot has not moved radius from here for duration (the mission&apos;s progress check)"/>
            </MetadataFields>
        </Condition>
        <Condition ID="IsTargetKind">
            <input_port name="kind" type="std::string">the kind to match (one of: frontier | proposal | trolley)</input_port>
            <input_port name="target_kind" type="std::string" default="{target_kind}">the kind SelectNextTarget gave</input_port>
            <MetadataFields>
                <Metadata description="SUCCESS when target_kind is kind"/>
            </MetadataFields>
        </Condition>
        <Action ID="LogEvent">
            <input_port name="message" type="std::string">what happened (literal text or a blackboard entry)</input_port>
            <MetadataFields>
                <Metadata description="add a line to the mission&apos;s events"/>
            </MetadataFields>
        </Action>
        <Action ID="MarkTrolleyFailed">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: release_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="put_off_failed_approach" type="bool" default="true">a trolley whose approach failed is put off (selection.max_deferrals) before it is given up</input_port>
            <input_port name="put_off_failed_grasp" type="bool" default="true">a trolley whose grasp failed (its three attempts used) is put off (selection.max_deferrals) before it is given up</input_port>
            <input_port name="put_off_failed_return" type="bool" default="true">a held trolley whose return to the dock failed is put down and put off (selection.max_deferrals) before it is given up</input_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">the trolley given up</input_port>
            <MetadataFields>
                <Metadata description="give up on the trolley (dropping it if held), with its reason"/>
            </MetadataFields>
        </Action>
        <Condition ID="MissionTimeElapsed">
            <input_port name="seconds" type="double">[s] of mission time (the robot's clock, from the start)</input_port>
            <MetadataFields>
                <Metadata description="the mission has run for the given time"/>
            </MetadataFields>
        </Condition>
        <Action ID="NavigateTo">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_path | goal_blocked | start_blocked | safety_stop | following_failed (docs/trees.md) (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="give_up_after" type="int" default="2">navigations to one place that fail before its target is not selected again</input_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">where to go (from SelectNextTarget)</input_port>
            <input_port name="viewpoint" type="bool" default="true">a frontier whose goal cannot be driven to is looked at once from a viewpoint</input_port>
            <MetadataFields>
                <Metadata description="plan (Hybrid A*) and follow (NMPC) to the target&apos;s goal; a frontier is done when explored"/>
            </MetadataFields>
        </Action>
        <Action ID="NavigateToPose">
            <input_port name="any_heading" type="bool" default="false">the drive may end with any heading</input_port>
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: no_free_pose | no_path | goal_blocked | start_blocked | safety_stop | following_failed (docs/trees.md) (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <input_port name="goal" type="trolleybot::Pose2">the pose: "x;y;yaw" [m, m, rad] or a blackboard entry such as {dock}</input_port>
            <input_port name="radius" type="double" default="0.0">[m] when the goal itself is blocked, a free pose up to this far from it</input_port>
            <MetadataFields>
                <Metadata description="plan and follow to a pose (&quot;x;y;yaw&quot; or {dock}), with or without a trolley"/>
            </MetadataFields>
        </Action>
        <Action ID="Release">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: not_holding | release_failed | away_from_dock (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <MetadataFields>
                <Metadata description="let go of the trolley (SUCCESS when at the dock)"/>
            </MetadataFields>
        </Action>
        <Action ID="ReturnToDock">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: not_holding | no_path | goal_blocked | start_blocked | safety_stop | following_failed (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <MetadataFields>
                <Metadata description="carry the held trolley to the dock (FAILURE not_holding when nothing is held)"/>
            </MetadataFields>
        </Action>
        <Action ID="SelectNextTarget">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: nothing_left (nothing reachable is left: the frontiers left are given up) (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <output_port name="goal" type="trolleybot::Pose2">the target's goal pose (for ComputePathToPose / NavigateToPose)</output_port>
            <input_port name="kinds" type="std::string" default="frontier,proposal,trolley">the kinds of target to consider, comma-separated (comma-separated, each one of: frontier | proposal | trolley)</input_port>
            <input_port name="recheck_wait" type="double" default="10">[s] when targets are left but none is reachable, select again every second for this long before they are given up (someone may stand in the way for a while)</input_port>
            <output_port name="target" type="trolleybot::skills::Target">the next target (goal pose, point, id, room, group)</output_port>
            <output_port name="target_kind" type="std::string">frontier | proposal | trolley</output_port>
            <MetadataFields>
                <Metadata description="TSP-PC target selection (paper Sec. IV); FAILURE when no target is left"/>
            </MetadataFields>
        </Action>
        <Action ID="SelectSearchViewpoint">
            <output_port name="error_code" type="std::string" default="{error_code}">why it failed: nothing_missing | searched (every viewpoint looked from) (none on success)</output_port>
            <output_port name="error_msg" type="std::string" default="{error_msg}">why it failed, in words</output_port>
            <output_port name="goal" type="trolleybot::Pose2">the viewpoint, heading from the robot towards it (for NavigateToPose)</output_port>
            <input_port name="max_time" type="double" default="300">[s] a search ends this long after it began, viewpoints left or not (the mission has a time limit, and a trolley wrongly taken for gone is searched for in vain)</input_port>
            <input_port name="near_seen_weight" type="double" default="2.0">metres of driving one metre nearer to where a gone trolley was seen is worth (0: the viewpoint nearest the robot first)</input_port>
            <input_port name="range" type="double" default="6.0">[m] a trolley within this of a viewpoint, in line of sight, becomes a proposal</input_port>
            <input_port name="settle_time" type="double" default="30">[s] someone moving a trolley may still be pushing it this long after it was found gone: floor seen from near only before then is searched too</input_port>
            <MetadataFields>
                <Metadata description="the next place to look from for trolleys someone moved and the mission has not found again"/>
            </MetadataFields>
        </Action>
        <Condition ID="TargetExplored">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a frontier target</input_port>
            <MetadataFields>
                <Metadata description="the frontier target is explored (no frontier near it)"/>
            </MetadataFields>
        </Condition>
        <Condition ID="TrolleyConfirmed">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a proposal or trolley target</input_port>
            <MetadataFields>
                <Metadata description="the target is a confirmed trolley"/>
            </MetadataFields>
        </Condition>
        <Condition ID="TrolleyGone">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">the trolley target being collected</input_port>
            <MetadataFields>
                <Metadata description="the target trolley is not where it was seen (in clear view and not detected: moved)"/>
            </MetadataFields>
        </Condition>
        <Condition ID="TrolleyInView">
            <MetadataFields>
                <Metadata description="the camera sees a confirmed trolley not yet collected (and the gripper is empty)"/>
            </MetadataFields>
        </Condition>
        <Condition ID="TrolleySlipped">
            <input_port name="max_slips" type="int" default="3">slips of one trolley gone back for; one more and it is failed</input_port>
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">the trolley target being collected</input_port>
            <MetadataFields>
                <Metadata description="the target trolley slipped out on its way to the dock (once per slip, up to max_slips)"/>
            </MetadataFields>
        </Condition>
    </TreeNodesModel>
</root>
