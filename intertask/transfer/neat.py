"""rho for NEAT populations: Algorithm 1 of seed 001 (seed 002 §2.1), with seed 002's rho_I and half-links.

For every network pi_source of the source population (the **whole**
population is transferred, seed 001 fn 1 / seed 002 fn 5):

1. pi_target gets one input per target state variable, one output per
   target action and the source's hidden nodes, and no links;
2. psi maps each target node to a source node: chi_X on inputs, chi_A on
   outputs, the identity correspondence delta on hidden nodes;
3. for every ordered pair (n_i, n_j) of target nodes whose psi-images are
   linked in pi_source, a link n_i -> n_j with the same weight.

Step 3 is done from the source side -- for each source link u -> v, a link
from every target node in psi^-1(u) to every one in psi^-1(v) -- which
creates exactly the same links as the loop over all pairs.  A link keeps its
enabled flag (a disabled gene stays disabled: the phenotype is the same, and
crossover can re-enable it, as in the source).  Nodes take their bias,
response and activation from their psi-image.

* **rho_I** (an incomplete mapping, seed 002 §2.2): psi is partial, so
  unmapped nodes get no links from step 3; then every input/output pair
  that involves an unmapped input or output and has no link gets one, with a
  random weight from the distribution a from-scratch genome draws from
  (seed 002 footnote 2; here neat-python's weight initialisation, the same
  call NEAT makes for a new genome), and an unmapped output node gets a
  from-scratch bias.  ``fill="all"`` is the literal reading of §2.2: fill
  *every* input/output pair without a link gene, mapped or not.
* **half-links** (``links="half"``, seed 002 §6.1): a target input -> output
  link is made only where a *known* input meets a *known* output or a
  *novel* input a *novel* output.  Known means the target task has the
  source's very name for it (SJS: job types 1 and 2; Keepaway: K1-K3, T1-T2
  and their passes), novel means it does not (job types 3 and 4; K4, T3).
  Under chi_H that copies the source's input -> output matrix once per block
  of the diagonal and halves the direct links.  It applies to the fill of
  rho_I too (novel inputs are filled towards novel outputs only).  Links to
  and from hidden nodes are copied as Algorithm 1 says.

Node keys: target inputs are neat-python's ``-1 .. -n_in``, outputs ``0 ..
n_out - 1``; a source hidden node ``h`` becomes ``h + (n_out_target -
n_out_source)`` in every genome, so the hidden nodes NEAT grew in one
species keep one key across the population.  Innovation numbers: one per
target link (in, out), the same in every genome of the population, numbered
in sorted order after the target learner's own counter; the learner's node
and innovation counters then move past them, and the population is
speciated in the target (:meth:`NEATPopulation.replace_population`).
"""

from __future__ import annotations

from intertask.transfer.mapping import InterTaskMapping

LINKS = ("full", "half")
FILLS = ("unmapped", "all")


def _psi(mapping: InterTaskMapping, source, target):
    """psi on inputs and outputs as neat-python keys: target key -> source key (None: unmapped)."""
    var = mapping.variable_index_map()
    act = mapping.action_index_map()
    psi_in = {-(j + 1): (None if s is None else -(s + 1)) for j, s in enumerate(var)}
    psi_out = {k: s for k, s in enumerate(act)}
    known_in = {-(j + 1): name in set(source.variable_names) for j, name in enumerate(target.variable_names)}
    known_out = {k: name in set(source.action_names) for k, name in enumerate(target.action_names)}
    return psi_in, psi_out, known_in, known_out


def rho_population(source, target, mapping: InterTaskMapping, links: str = "full", fill: str = "unmapped") -> dict:
    """Replace ``target``'s population with ``source``'s, translated through ``mapping``; returns what was done.

    ``source`` and ``target`` are :class:`~intertask.learners.neat.NEATPopulation`
    objects for the source and the target task; ``mapping`` is chi_X / chi_A
    between them (complete: rho_H or rho_L; partial: rho_I).
    """
    if links not in LINKS:
        raise ValueError(f"links must be one of {', '.join(LINKS)}, got {links!r}")
    if fill not in FILLS:
        raise ValueError(f"fill must be one of {', '.join(FILLS)}, got {fill!r}")
    mapping.check_tasks(source, target)
    psi_in, psi_out, known_in, known_out = _psi(mapping, source, target)
    hidden_shift = target.n_outputs - source.n_outputs
    gc = target.config.genome_config
    known = {**known_in, **known_out}

    def is_direct(i, o):
        return i < 0 and 0 <= o < target.n_outputs

    planned = []  # per genome: (nodes {key: (source node or None)}, links {(i, o): (weight, enabled, copied)})
    copied = filled = dropped_half = hidden = 0
    with target.rng_scope():  # every random number (fill weights, new biases) from the target learner's seeded stream
        for g_s in source.genomes:
            inverse: dict[int, list[int]] = {}
            for t, s in psi_in.items():
                if s is not None:
                    inverse.setdefault(s, []).append(t)
            for t, s in psi_out.items():
                if s is not None:
                    inverse.setdefault(s, []).append(t)
            nodes = {}
            for k in range(target.n_outputs):
                nodes[k] = g_s.nodes[psi_out[k]] if psi_out[k] is not None else None
            for h, ng in g_s.nodes.items():
                if h >= source.n_outputs:
                    nodes[h + hidden_shift] = ng
                    inverse[h] = [h + hidden_shift]
                    hidden += 1
            new_links = {}
            for (u, v), cg in g_s.connections.items():
                for ni in inverse.get(u, ()):
                    for nj in inverse.get(v, ()):
                        if links == "half" and is_direct(ni, nj) and known[ni] != known[nj]:
                            dropped_half += 1
                            continue
                        new_links[(ni, nj)] = (cg.weight, cg.enabled)
                        copied += 1
            for i in psi_in:
                for o in psi_out:
                    if (i, o) in new_links:
                        continue
                    if fill == "unmapped" and psi_in[i] is not None and psi_out[o] is not None:
                        continue
                    if links == "half" and known[i] != known[o]:
                        continue
                    probe = gc.connection_gene_type((i, o), innovation=0)
                    probe.init_attributes(gc)  # the from-scratch weight distribution
                    new_links[(i, o)] = (probe.weight, True)
                    filled += 1
            planned.append((nodes, new_links))
        # one innovation number per target link, the same in every genome
        tracker = target.reproduction.innovation_tracker
        tracker.reset_generation()
        innovation = {key: tracker.get_innovation_number(key[0], key[1], "transfer") for key in sorted({k for _, ls in planned for k in ls})}
        tracker.reset_generation()
        genomes = []
        for nodes, new_links in planned:
            g = target.config.genome_type(0)
            for key, src in sorted(nodes.items()):
                if src is None:
                    g.nodes[key] = g.create_node(gc, key)  # an unmapped output: a from-scratch node (random bias)
                else:
                    n = src.copy()
                    n.key = key
                    g.nodes[key] = n
            for key, (w, enabled) in new_links.items():
                cg = gc.connection_gene_type(key, innovation=innovation[key])
                cg.weight, cg.enabled = float(w), bool(enabled)
                g.connections[key] = cg
            genomes.append(g)
    target.replace_population(genomes)
    complete = mapping.is_complete
    return {
        "functional": "rho_H" if complete else "rho_I",
        "mapping": mapping.name,
        "links": links,
        "fill": fill,
        "genomes": len(genomes),
        "species": len(target.species.species),
        "links_copied": copied,
        "links_filled": filled,
        "links_left_out_by_half": dropped_half,
        "hidden_nodes": hidden,
    }
