"""Joint kinematics: trajectories, angle conventions, splines, landmarks, wing motion, files and trials."""
