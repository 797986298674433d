"""Observer components of the thesis (4.6, 4.11-4.12): the output matrix C, the wheel-speed Kalman
filter, innovation/NIS bookkeeping, the rate-gyro steering correction and the rider-CoM estimate.
Each module stands alone; the assembled observer step plugs them into the multibody model."""
