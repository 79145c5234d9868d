//! Control laws and reference trajectories, free of any FMI concern.
