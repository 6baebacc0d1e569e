"""NEAT (Stanley & Miikkulainen 2002) policy search, on neat-python 2.x: the ``neat`` learner family.

Seeds 001 and 002 evolve neural-network action selectors with NEAT and
transfer whole populations between task sizes.  neat-python is the genetic
algorithm (``neat-python>=2.0,<3``); this package wraps it for what the
papers' experiments need -- every random number from the trial's seed, the
generation's phenotypes as arrays a task scores in one compiled call, JSON
population files -- and does not change it:

* :mod:`.config` -- ``defaults.toml`` (every value the papers leave open, with
  its reason), validation with one-line errors, rendering for neat-python;
* :mod:`.phenotype` -- a genome as :class:`intertask.networks.FeedForwardNetworks`;
* :mod:`.population` -- :class:`NEATPopulation`: build, ask (``networks()``) /
  tell (``tell(fitness)``), save / load.

**The population learner protocol** (kind ``population``), which a task's
generational trainer relies on (SJS: :mod:`intertask.envs.sjs.training`;
Keepaway's can be the same loop)::

    learner.check_task(task)        # refuses a task of another size, one line
    learner.networks()              # this generation's phenotypes, FeedForwardNetworks, genome order
    learner.tell(fitness)           # one fitness per network -> the next generation
    learner.generation, learner.size

The population transfer rho (Algorithm 1 of seed 001, seed 002 §2) is in
:mod:`intertask.transfer.neat`; it reads and writes the genomes here.
"""

from intertask.learners.neat.config import NEATConfigError, load_settings
from intertask.learners.neat.population import NEATPopulation


def build(task, seed: int = 0, config=None, pop_size: int | None = None) -> NEATPopulation:
    """The learner registry's factory (spec ``[learner]`` options: ``config``, a TOML file; ``pop_size``)."""
    return NEATPopulation.build(task, seed=seed, config=config, pop_size=pop_size)


def load(path) -> NEATPopulation:
    """The learner registry's loader: a JSON population file."""
    return NEATPopulation.from_file(path)


__all__ = ["NEATPopulation", "NEATConfigError", "load_settings", "build", "load"]
