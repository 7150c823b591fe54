<?xml version="1.0"?>
<!-- Edit 2 (docs/trees.md): subtrees/explore_target.xml re-planning every
     2 s while following (Nav2's navigate_w_replanning pattern): the plan
     (ComputePathToPose) under a RateController of 0.5 Hz beside the
     follower (FollowPath) in a PipelineSequence, so the robot follows the
     last path while the next is due. Done when the frontier is explored;
     reached and still open, or not reachable: given up (the next selection
     moves on; a frontier never reached may come back once). -->
<root BTCPP_format="4">
  <BehaviorTree ID="ExploreTarget">
    <ReactiveSequence>
      <Inverter><TrolleyInView/></Inverter>
      <Fallback>
        <ReactiveFallback>
          <TargetExplored target="{target}"/>
          <Sequence>
            <!-- A plan or a drive that fails: back up a little and try once more (Nav2's recovery). -->
            <RecoveryNode number_of_retries="1">
              <PipelineSequence>
                <RateController hz="0.5">
                  <ComputePathToPose goal="{goal}" any_heading="true" path="{path}"/>
                </RateController>
                <FollowPath path="{path}"/>
              </PipelineSequence>
              <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
            </RecoveryNode>
            <TargetExplored target="{target}"/>
          </Sequence>
        </ReactiveFallback>
        <ForceFailure><GiveUpTarget target="{target}" reason="reached or unreachable and still open"/></ForceFailure>
      </Fallback>
    </ReactiveSequence>
  </BehaviorTree>
</root>
