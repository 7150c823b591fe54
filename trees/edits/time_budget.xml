<?xml version="1.0"?>
<!-- Edit 3 (docs/trees.md): the default mission within a mission-time budget
     (here 300 s of the robot's clock). When it is used up, exploring stops:
     a held trolley is brought home and released, otherwise the robot drives
     back to the dock, and the mission ends there with an event saying why
     (outcome incomplete: the tree succeeded before exploration finished).
     Stuck before the budget: gave_up, as in the default tree. -->
<root BTCPP_format="4" main_tree_to_execute="FindAndFetchWithinBudget">
  <include path="../subtrees/collect_trolley.xml"/>
  <include path="../subtrees/explore_target.xml"/>

  <BehaviorTree ID="FindAndFetchWithinBudget">
    <Fallback name="mission">
      <Sequence name="within_budget">
        <ReactiveSequence name="until_stuck_or_budget">
          <Inverter><IsStuck radius="0.3" duration="180"/></Inverter>
          <Inverter><MissionTimeElapsed seconds="300"/></Inverter>
          <ForceSuccess>
            <KeepRunningUntilFailure name="cycles">
              <Sequence name="cycle">
                <SelectNextTarget target="{target}" target_kind="{target_kind}"/>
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
                        <InspectProposal target="{target}"/>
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
        </ReactiveSequence>
        <ExplorationComplete/>
      </Sequence>
      <Sequence name="budget_used_up">
        <MissionTimeElapsed seconds="300"/>
        <LogEvent message="mission-time budget of 300 s used up: exploring stops, the robot goes back to the dock"/>
        <Fallback name="home">
          <Sequence name="bring_the_held_trolley">
            <IsHolding/>
            <RecoveryNode number_of_retries="3">
              <ReturnToDock/>
              <Sequence>
                <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
                <Sleep msec="1000"/>
              </Sequence>
            </RecoveryNode>
            <Release/>
            <ForceSuccess><BackUp distance="1.0"/></ForceSuccess>
          </Sequence>
          <NavigateToPose goal="{dock}" radius="2.0" any_heading="true"/>
        </Fallback>
        <LogEvent message="at the dock: the mission ends within its budget"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>
