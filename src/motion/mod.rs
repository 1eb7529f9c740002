//! From commands to motion: binding parametric commands to the rope as it lies (paper §4.1),
//! the inverse synthesis the graphic editor needs (paper §5), and arm plans.
