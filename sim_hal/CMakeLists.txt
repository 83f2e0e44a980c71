# sim_hal: the simulated hardware (world, plant, motor controllers, camera, sim clock).
