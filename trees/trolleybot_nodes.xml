<root BTCPP_format="4">
    <TreeNodesModel>
        <Action ID="ApproachTrolley">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a trolley target</input_port>
            <MetadataFields>
                <Metadata description="coarse-to-fine: the pre-grasp pose, then straight to the handle"/>
            </MetadataFields>
        </Action>
        <Action ID="BackUp">
            <input_port name="distance" type="double" default="1.0">[m] how far to reverse</input_port>
            <MetadataFields>
                <Metadata description="reverse in a straight line, as far as there is room"/>
            </MetadataFields>
        </Action>
        <Condition ID="ExplorationComplete">
            <MetadataFields>
                <Metadata description="no open frontier, pending proposal or confirmed trolley is left"/>
            </MetadataFields>
        </Condition>
        <Action ID="Grasp">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">the trolley to take</input_port>
            <MetadataFields>
                <Metadata description="take the trolley&apos;s handle"/>
            </MetadataFields>
        </Action>
        <Action ID="InspectProposal">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a proposal target</input_port>
            <MetadataFields>
                <Metadata description="drive to the proposal&apos;s viewpoint and look; two looks without a trolley reject it"/>
            </MetadataFields>
        </Action>
        <Condition ID="IsTargetKind">
            <input_port name="kind" type="std::string">frontier | proposal | trolley</input_port>
            <input_port name="target_kind" type="std::string" default="{target_kind}">the kind SelectNextTarget gave</input_port>
            <MetadataFields>
                <Metadata description="SUCCESS when target_kind is kind"/>
            </MetadataFields>
        </Condition>
        <Action ID="MarkTrolleyFailed">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">the trolley given up</input_port>
            <MetadataFields>
                <Metadata description="give up on the trolley (dropping it if held), with its reason"/>
            </MetadataFields>
        </Action>
        <Action ID="NavigateTo">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">where to go</input_port>
            <MetadataFields>
                <Metadata description="plan (Hybrid A*) and follow (NMPC) to the target&apos;s goal; a frontier is done when explored"/>
            </MetadataFields>
        </Action>
        <Action ID="Release">
            <MetadataFields>
                <Metadata description="let go of the trolley (SUCCESS when at the dock)"/>
            </MetadataFields>
        </Action>
        <Action ID="ReturnToDock">
            <MetadataFields>
                <Metadata description="carry the held trolley to the dock"/>
            </MetadataFields>
        </Action>
        <Action ID="SelectNextTarget">
            <input_port name="kinds" type="std::string" default="frontier,proposal,trolley">the kinds of target to consider</input_port>
            <output_port name="target" type="trolleybot::skills::Target">the next target (goal pose, point, id, room, group)</output_port>
            <output_port name="target_kind" type="std::string">frontier | proposal | trolley</output_port>
            <MetadataFields>
                <Metadata description="TSP-PC target selection (paper Sec. IV); FAILURE when no target is left"/>
            </MetadataFields>
        </Action>
        <Condition ID="TrolleyConfirmed">
            <input_port name="target" type="trolleybot::skills::Target" default="{target}">a proposal or trolley target</input_port>
            <MetadataFields>
                <Metadata description="the target is a confirmed trolley"/>
            </MetadataFields>
        </Condition>
        <Condition ID="TrolleyInView">
            <MetadataFields>
                <Metadata description="the camera sees a confirmed trolley not yet collected (and the gripper is empty)"/>
            </MetadataFields>
        </Condition>
    </TreeNodesModel>
</root>
