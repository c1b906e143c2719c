"""Simulates a small corridor with the real JuPedSim and writes its SQLite trajectory file.

    python simulate.py OUT.sqlite
"""
import sys

import jupedsim as jps
import shapely

out = sys.argv[1]
area = shapely.Polygon([(0, 0), (24, 0), (24, 5), (0, 5)])
exit_area = shapely.Polygon([(22, 0), (24, 0), (24, 5), (22, 5)])
sim = jps.Simulation(
    model=jps.CollisionFreeSpeedModel(),
    geometry=area,
    trajectory_writer=jps.SqliteTrajectoryWriter(output_file=out, every_nth_frame=4),
)
exit_id = sim.add_exit_stage(exit_area.exterior.coords[:-1])
journey = sim.add_journey(jps.JourneyDescription([exit_id]))
# 30 people in pairs and alone, starting at the left end.
for i in range(30):
    x = 0.5 + 0.7 * (i // 6)
    y = 0.5 + 0.8 * (i % 6)
    sim.add_agent(
        jps.CollisionFreeSpeedModelAgentParameters(
            journey_id=journey, stage_id=exit_id, position=(x, y), desired_speed=1.0 + 0.02 * (i % 7)
        )
    )
while sim.agent_count() > 0 and sim.iteration_count() < 6000:
    sim.iterate()
print(f"simulated {sim.iteration_count()} iterations of {sim.delta_time()} s")
