//! The simulated cell: rope physics, table, gripper, overhead camera renderer, controller.
