--set sim.faults.people=2
--set world_model.localization.enabled=true
skills:
  targets:
    strategy: fael
