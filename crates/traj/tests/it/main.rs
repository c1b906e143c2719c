//! Integration tests of crowdfit_traj: the CSV format, bad input, and the real data sets.

mod csv_format;
mod hostile;
mod real_data;
