<?xml version="1.0"?>
<!-- The default mission (paper Sec. IV, V-C): explore an unknown building,
     inspect proposals, collect every trolley to the dock, resume exploring,
     until no frontier, proposal or confirmed trolley is left; then, when
     a trolley someone moved was not found again, look for it from
     viewpoints that see the explored floor.
     Every cycle re-selects the next target through the TSP-PC (an
     interrupted goal is not remembered: it is selected again if it is still
     the best). A trolley that comes into view interrupts exploring and
     inspecting at once. A cycle that fails (its target could not be reached,
     inspected or collected: the node says why in {error_code}) is not the
     mission's failure: the next cycle selects again, the failed target put
     off or given up by its node. The mission gives up when the robot has
     not moved 0.3 m for 180 s (IsStuck, checked every tick).
     Node reference: docs/trees.md. -->
<root BTCPP_format="4" main_tree_to_execute="FindAndFetch">
  <include path="subtrees/collect_trolley.xml"/>
  <include path="subtrees/explore_target.xml"/>

  <BehaviorTree ID="FindAndFetch">
    <Sequence name="mission">
      <ReactiveSequence name="unless_stuck">
        <Inverter><IsStuck radius="0.3" duration="180"/></Inverter>
        <!-- Rounds: the cycles until nothing is left to select, then one
             look from a search viewpoint when a trolley someone moved has
             not been found again (a new proposal on the way starts the
             next round's cycles); the rounds end when SelectSearchViewpoint
             finds nothing missing or every viewpoint looked from. -->
        <ForceSuccess>
          <KeepRunningUntilFailure name="rounds">
            <Sequence name="round">
              <!-- The loop ends when SelectNextTarget finds nothing left (FAILURE): that is its normal end. -->
              <ForceSuccess>
                <KeepRunningUntilFailure name="cycles">
                  <Sequence name="cycle">
                    <SelectNextTarget target="{target}" target_kind="{target_kind}"/>
                    <!-- A failed cycle is retried by the next selection (see above). -->
                    <ForceSuccess>
                      <Fallback name="by_kind">
                        <Sequence>
                          <IsTargetKind target_kind="{target_kind}" kind="trolley"/>
                          <SubTree ID="CollectTrolley" target="{target}"/>
                        </Sequence>
                        <Sequence>
                          <IsTargetKind target_kind="{target_kind}" kind="proposal"/>
                          <ReactiveSequence>
                            <Inverter><TrolleyInView/></Inverter>
                            <!-- As in ExploreTarget: a failed drive is retried once
                                 after clearing what the scan sees through and
                                 backing up (or waiting, boxed in: such a failure
                                 does not count against the proposal). -->
                            <RecoveryNode number_of_retries="1">
                              <InspectProposal target="{target}"/>
                              <Sequence name="clear_and_back_up">
                                <ClearMapAround radius="3.0"/>
                                <Fallback>
                                  <BackUp distance="0.5"/>
                                  <DriveOnHeading distance="0.5"/>
                                  <Sleep msec="2000"/>
                                </Fallback>
                              </Sequence>
                            </RecoveryNode>
                          </ReactiveSequence>
                        </Sequence>
                        <Sequence>
                          <IsTargetKind target_kind="{target_kind}" kind="frontier"/>
                          <SubTree ID="ExploreTarget" target="{target}"/>
                        </Sequence>
                      </Fallback>
                    </ForceSuccess>
                  </Sequence>
                </KeepRunningUntilFailure>
              </ForceSuccess>
              <!-- 600 s, not the node's 300: on office seed 9 (stop 51) the
                   search had looked from 6 of 12 viewpoints at 300 s, the
                   moved trolley in the room next door. -->
              <SelectSearchViewpoint goal="{search_goal}" max_time="600"/>
              <ForceSuccess>
                <ReactiveSequence name="search">
                  <Inverter><TrolleyInView/></Inverter>
                  <!-- A blocked start (someone beside the robot) is cleared and
                       backed out of (or waited for) once, as in ExploreTarget:
                       failing at once spent all 16 viewpoints of office seed 6
                       in 4 s. -->
                  <RecoveryNode number_of_retries="1">
                    <NavigateToPose goal="{search_goal}" radius="1.5" any_heading="true"/>
                    <Sequence name="clear_and_back_up">
                      <ClearMapAround radius="3.0"/>
                      <Fallback>
                        <BackUp distance="0.5"/>
                        <DriveOnHeading distance="0.5"/>
                        <Sleep msec="2000"/>
                      </Fallback>
                    </Sequence>
                  </RecoveryNode>
                </ReactiveSequence>
              </ForceSuccess>
            </Sequence>
          </KeepRunningUntilFailure>
        </ForceSuccess>
      </ReactiveSequence>
      <ExplorationComplete/>
    </Sequence>
  </BehaviorTree>
</root>
