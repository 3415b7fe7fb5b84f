"""Small Python optimizers for the suite tests (imported by name by the suite runner)."""
import numpy as np

import pendubench


def random_search(objective, context):
    """Uniform batches of 20 until the Objective stops the run."""
    rng = np.random.default_rng(context.seed)
    lower, upper = objective.bounds
    while True:
        objective.fitness_batch(lower + rng.random((20, objective.dimension)) * (upper - lower))


def failing(objective, context):
    lower, upper = objective.bounds
    for k in range(2):  # near a corner of the box: far from any target, so the run goes on to the raise
        objective.fitness(lower + 0.05 * (k + 1) * (upper - lower))
    raise ValueError("deliberate failure")


def sequence_points(dimension_bounds, seed):
    lower, upper = dimension_bounds
    return lower + np.random.default_rng(seed).random((12, lower.size)) * (upper - lower)


def run_sequence(objective, x):
    """A fixed mix of every kind of evaluation."""
    for row in x[:3]:
        objective.fitness(row)
    objective.fitness_batch(x[3:7])
    objective.residual(x[7])
    objective.jacobian(x[8])
    objective.constraints(x[9])
    objective.constraint_jacobian(x[10])
    objective.fitness(x[11])


def sequence(objective, context):
    run_sequence(objective, sequence_points(objective.bounds, context.seed))
    return {"status": "stalled", "message": "sequence done", "backend_code": 7}


def start_recorder(objective, context):
    objective.fitness(context.start)
    return {"status": "stalled", "message": "start " + ",".join(repr(float(v)) for v in context.start)}


start_recorder.takes_start = True


def no_start(objective, context):
    return {"status": "stalled", "message": f"start {context.start}"}


def bad_status(objective, context):
    lower, upper = objective.bounds
    objective.fitness(lower + 0.05 * (upper - lower))
    return {"status": "splendid"}
