<?xml version="1.0"?>
<!-- Exploration only, re-selecting while driving as explore_lite (m-explore)
     does: its makePlan runs at planner_frequency (0.33 Hz) and sends
     move_base a new goal while the robot drives. Here the selection and the
     plan run under a RateController of 0.33 Hz beside the follower in a
     PipelineSequence, so the robot follows the last path while the next
     selection and plan are due. A goal the robot could not plan to or
     follow is given up (explore_lite blacklists a goal move_base aborted;
     one the robot got no nearer to for progress_timeout is blacklisted by
     the strategy itself). Meant for skills.targets.strategy=explore_lite
     (docs/exploration.md), runs with any strategy. -->
<root BTCPP_format="4" main_tree_to_execute="ExploreLite">
  <BehaviorTree ID="ExploreLite">
    <ReactiveSequence>
      <Inverter><IsStuck radius="0.3" duration="180"/></Inverter>
      <ForceSuccess>
        <KeepRunningUntilFailure>
          <Sequence>
            <SelectNextTarget kinds="frontier" target="{target}" goal="{goal}"/>
            <Script code="reselect := false"/>
            <ForceSuccess>
              <Fallback>
                <PipelineSequence>
                  <RateController hz="0.33">
                    <Sequence>
                      <!-- The first tick plans to the target just selected; every later one
                           (3 s apart) selects again first. -->
                      <Fallback>
                        <ScriptCondition code="!reselect"/>
                        <SelectNextTarget kinds="frontier" target="{target}" goal="{goal}"/>
                      </Fallback>
                      <Script code="reselect = true"/>
                      <ComputePathToPose goal="{goal}" any_heading="true" path="{path}"/>
                    </Sequence>
                  </RateController>
                  <FollowPath path="{path}"/>
                </PipelineSequence>
                <ForceFailure><GiveUpTarget target="{target}" reason="no path to it, or following failed"/></ForceFailure>
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </KeepRunningUntilFailure>
      </ForceSuccess>
    </ReactiveSequence>
  </BehaviorTree>
</root>
