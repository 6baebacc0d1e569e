"""A neat-python genome's phenotype as :class:`intertask.networks.FeedForwardNetworks` arrays.

The same network neat-python's ``FeedForwardNetwork.create`` builds: only
the enabled links count; the nodes evaluated are those an output depends on
(every output, and every hidden node from which an output can be reached),
each as ``act(bias + response * sum(weight * value))``; an output or hidden
node with no incoming link outputs ``act(bias)``.  neat-python finds the
order with a quadratic layer search; here a topological sort (Kahn) gives an
order in linear time -- any order in which every node follows its sources
computes the same values.

Node ids: neat-python's input keys ``-1 .. -n_in`` become local ``0 ..
n_in - 1``, output keys ``0 .. n_out - 1`` become ``n_in .. n_in + n_out -
1``, hidden keys follow in increasing key order.
"""

from __future__ import annotations

from collections import defaultdict, deque

from intertask.networks import FeedForwardNetworks


def genome_entries(genome, n_inputs: int, n_outputs: int):
    """``(n_nodes, entries)`` of one genome, for :meth:`FeedForwardNetworks.from_entries`."""
    enabled = [cg for cg in genome.connections.values() if cg.enabled]
    incoming = defaultdict(list)
    for cg in enabled:
        incoming[cg.key[1]].append(cg)
    # the nodes an output depends on (backwards from the outputs; inputs are not nodes)
    required = set(range(n_outputs))
    frontier = list(required)
    while frontier:
        node = frontier.pop()
        for cg in incoming[node]:
            src = cg.key[0]
            if src >= 0 and src not in required:
                required.add(src)
                frontier.append(src)
    hidden = sorted(k for k in required if k >= n_outputs)
    local = {-(i + 1): i for i in range(n_inputs)}
    local.update({o: n_inputs + o for o in range(n_outputs)})
    local.update({h: n_inputs + n_outputs + r for r, h in enumerate(hidden)})
    # topological order over the required nodes (links from inputs are always ready)
    pending = {n: sum(1 for cg in incoming[n] if cg.key[0] >= 0) for n in required}
    consumers = defaultdict(list)
    for n in required:
        for cg in incoming[n]:
            if cg.key[0] >= 0:
                consumers[cg.key[0]].append(n)
    ready = deque(sorted(n for n, c in pending.items() if c == 0))
    entries = []
    while ready:
        n = ready.popleft()
        ng = genome.nodes[n]
        links = sorted((local[cg.key[0]], cg.weight) for cg in incoming[n] if cg.key[0] < 0 or cg.key[0] in required)
        entries.append((local[n], ng.bias, ng.response, ng.activation, links))
        for m in consumers[n]:
            pending[m] -= 1
            if pending[m] == 0:
                ready.append(m)
    if len(entries) != len(required):
        raise ValueError(f"genome {genome.key} has a cycle among its enabled links: it is not feed-forward")
    for n in required:
        if genome.nodes[n].aggregation != "sum":
            raise ValueError(f"genome {genome.key} node {n} aggregates by {genome.nodes[n].aggregation!r}; the phenotype arrays sum")
    return n_inputs + n_outputs + len(hidden), entries


def to_feedforward(genomes, n_inputs: int, n_outputs: int) -> FeedForwardNetworks:
    """The phenotypes of ``genomes`` (in that order) as one population of arrays."""
    return FeedForwardNetworks.from_entries(n_inputs, n_outputs, [genome_entries(g, n_inputs, n_outputs) for g in genomes])
