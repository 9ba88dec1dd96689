"""Driving an arm through its LCM driver (docs/hardware.md): the message codecs of
drake-franka-driver and drake-iiwa-driver (`messages`), the controller's real-time loop
against a driver (`controller`: ``polystab hardware``), the simulated driver in a process of
its own (`sim_driver`: ``polystab sim-driver``), the LCM log (`lcm_log`) and its replay in
Meshcat (`replay`). The diagrams themselves come from the factory (`BuildController`,
`BuildSimulatedDriver`): a driver is a config type and a builder, not a second diagram."""
