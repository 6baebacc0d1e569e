"""neat-python's ``DefaultGenome`` with its per-gene loops written out: the same genomes, fewer Python calls.

A generation of seed 002's SJS population (50 genomes of about 270 genes)
spends most of its time in neat-python's generic gene code, not in the
episodes: every crossover, mutation and distance goes through
``for attribute in gene._gene_attributes`` with a ``getattr(config,
name)`` per attribute per gene (some 140,000 of them a generation).
:class:`Genome` overrides the three loops -- :meth:`configure_crossover`,
the attribute part of :meth:`mutate`, and :meth:`distance` -- with code
that reads each rate once per call and builds genes directly.

It is *not* a new genetic algorithm.  Every override makes the calls to
``random`` that neat-python makes, in the same order, and the same
floating-point operations in the same order, so a seeded run gives
bit-identical genomes, species and fitnesses (``tests/test_neat_genome.py``
evolves both genome classes side by side and compares every gene).  The
structural mutations (add node, add link) are neat-python's own methods,
called as neat-python calls them.  Where a config uses gene or attribute
classes other than neat-python's defaults, each override hands the work to
neat-python's own method.

Two facts the crossover relies on, both checked rather than assumed:

* a child's links are a subset of the fitter parent's link keys (matching
  genes carry the fitter parent's key; the other parent's extra genes are
  never inherited), so when the fitter parent's links form no cycle, no
  subset can, and neat-python's per-gene ``creates_cycle`` test (a pass
  over the child's links for every gene) always answers "no".  The override
  runs one topological check of the parent instead and, should the parent
  have a cycle, falls back to neat-python's crossover;
* neat-python iterates the union of the parents' innovation numbers as a
  ``set``; the override builds the same set the same way, so genes are
  visited -- and random numbers drawn -- in the same order.
"""

from __future__ import annotations

import random

import neat
from neat.attributes import BoolAttribute, FloatAttribute, StringAttribute
from neat.genes import DefaultConnectionGene, DefaultNodeGene

_CONNECTION_ATTRIBUTES = ("weight", "enabled")
_NODE_ATTRIBUTES = ("bias", "response", "activation", "aggregation", "time_constant")


def _is_default_layout(gene_type, names) -> bool:
    attrs = getattr(gene_type, "_gene_attributes", ())
    return tuple(a.name for a in attrs) == names


def _float_mutator(attr: FloatAttribute, config):
    """``FloatAttribute.mutate_value`` with its rates read once: one ``random()``, then a perturbation or a fresh value."""
    rate = getattr(config, attr.mutate_rate_name)
    power = getattr(config, attr.mutate_power_name)
    lo = getattr(config, attr.min_value_name)
    hi = getattr(config, attr.max_value_name)
    replace_below = getattr(config, attr.replace_rate_name) + rate  # neat-python: r < replace_rate + mutate_rate
    draw, gauss = random.random, random.gauss

    def mutate(value):
        r = draw()
        if r < rate:
            return max(min(value + gauss(0.0, power), hi), lo)
        if r < replace_below:
            return attr.init_value(config)
        return value

    return mutate


def _bool_mutator(attr: BoolAttribute, config):
    """``BoolAttribute.mutate_value``: draws only when the (value-dependent) rate is positive."""
    base = getattr(config, attr.mutate_rate_name)
    rate_true = base + getattr(config, attr.rate_to_false_add_name)  # the rate when the value is True
    rate_false = base + getattr(config, attr.rate_to_true_add_name)
    draw = random.random

    def mutate(value):
        rate = rate_true if value else rate_false
        if rate > 0 and draw() < rate:
            return draw() < 0.5
        return value

    return mutate


def _string_mutator(attr: StringAttribute, config):
    """``StringAttribute.mutate_value``: draws only when the rate is positive."""
    rate = getattr(config, attr.mutate_rate_name)
    options = getattr(config, attr.options_name)
    draw, choice = random.random, random.choice

    def mutate(value):
        if rate > 0 and draw() < rate:
            return choice(options)
        return value

    return mutate


def _mutators(gene_type, config):
    """One mutate function per attribute of ``gene_type`` (in neat-python's order), or None for a layout we do not know."""
    out = []
    for attr in gene_type._gene_attributes:
        kind = type(attr)
        if kind is FloatAttribute:
            out.append((attr.name, _float_mutator(attr, config)))
        elif kind is BoolAttribute:
            out.append((attr.name, _bool_mutator(attr, config)))
        elif kind is StringAttribute:
            out.append((attr.name, _string_mutator(attr, config)))
        else:
            return None
    return tuple(out)


def _has_cycle(keys) -> bool:
    """Whether the directed graph of link ``keys`` (pairs) has a cycle, self-links included (Kahn's algorithm).

    Links out of input pins (negative keys in neat-python) are skipped: nothing links into an input, so no
    cycle runs through one, and most of a young genome's links start there.
    """
    successors: dict = {}
    indegree: dict = {}
    for a, b in keys:
        if a < 0:
            continue
        if a == b:
            return True
        successors.setdefault(a, []).append(b)
        indegree[b] = indegree.get(b, 0) + 1
        indegree.setdefault(a, 0)
    ready = [n for n, d in indegree.items() if d == 0]
    seen = 0
    while ready:
        n = ready.pop()
        seen += 1
        for m in successors.get(n, ()):
            indegree[m] -= 1
            if indegree[m] == 0:
                ready.append(m)
    return seen != len(indegree)


class Genome(neat.DefaultGenome):
    """``neat.DefaultGenome`` whose crossover, attribute mutation and distance run faster, drawing the same numbers."""

    def configure_crossover(self, genome1, genome2, config):
        if not (config.connection_gene_type is DefaultConnectionGene and config.node_gene_type is DefaultNodeGene
                and _is_default_layout(DefaultConnectionGene, _CONNECTION_ATTRIBUTES)
                and _is_default_layout(DefaultNodeGene, _NODE_ATTRIBUTES)):
            return super().configure_crossover(genome1, genome2, config)
        parent1, parent2 = (genome1, genome2) if genome1.fitness > genome2.fitness else (genome2, genome1)
        if config.feed_forward and _has_cycle(parent1.connections):
            return super().configure_crossover(genome1, genome2, config)
        p1 = {cg.innovation: cg for cg in parent1.connections.values()}
        p2 = {cg.innovation: cg for cg in parent2.connections.values()}
        innovations = set(p1.keys()) | set(p2.keys())  # built as neat-python builds it: the same iteration order
        draw = random.random
        new_conn = DefaultConnectionGene.__new__
        links = self.connections
        for innovation in innovations:
            cg1 = p1.get(innovation)
            if cg1 is None:
                continue
            cg2 = p2.get(innovation)
            gene = new_conn(DefaultConnectionGene)
            gene.key = cg1.key
            gene.innovation = cg1.innovation
            if cg2 is None or cg1.key != cg2.key:
                if cg2 is not None:  # an innovation number reused for another link: neat-python warns, then copies
                    import warnings

                    warnings.warn(f"Innovation number collision: innovation {innovation} assigned to both {cg1.key} and {cg2.key}. "
                                  "Treating as disjoint genes.", RuntimeWarning, stacklevel=2)
                gene.weight = cg1.weight
                gene.enabled = cg1.enabled
            else:  # BaseGene.crossover: one draw per attribute, then NEAT's 75 % disable rule
                gene.weight = cg1.weight if draw() > 0.5 else cg2.weight
                gene.enabled = cg1.enabled if draw() > 0.5 else cg2.enabled
                if (not cg1.enabled or not cg2.enabled) and draw() < 0.75:
                    gene.enabled = False
            links[gene.key] = gene
        new_node = DefaultNodeGene.__new__
        nodes2 = parent2.nodes
        for key, ng1 in parent1.nodes.items():
            ng2 = nodes2.get(key)
            node = new_node(DefaultNodeGene)
            node.key = key
            if ng2 is None:
                node.bias, node.response, node.activation = ng1.bias, ng1.response, ng1.activation
                node.aggregation, node.time_constant = ng1.aggregation, ng1.time_constant
            else:
                node.bias = ng1.bias if draw() > 0.5 else ng2.bias
                node.response = ng1.response if draw() > 0.5 else ng2.response
                node.activation = ng1.activation if draw() > 0.5 else ng2.activation
                node.aggregation = ng1.aggregation if draw() > 0.5 else ng2.aggregation
                node.time_constant = ng1.time_constant if draw() > 0.5 else ng2.time_constant
            self.nodes[key] = node

    def mutate(self, config):
        conn_plan = _mutators(config.connection_gene_type, config)
        node_plan = _mutators(config.node_gene_type, config)
        if conn_plan is None or node_plan is None:
            return super().mutate(config)
        self._mutate_structure(config)
        for plan, genes in ((conn_plan, self.connections.values()), (node_plan, self.nodes.values())):
            for gene in genes:
                for name, mutate in plan:
                    setattr(gene, name, mutate(getattr(gene, name)))

    def _mutate_structure(self, config):
        """The structural half of ``DefaultGenome.mutate``, as neat-python writes it."""
        draw = random.random
        if config.single_structural_mutation:
            div = max(1, (config.node_add_prob + config.node_delete_prob + config.conn_add_prob + config.conn_delete_prob))
            r = draw()
            if r < (config.node_add_prob / div):
                self.mutate_add_node(config)
            elif r < ((config.node_add_prob + config.node_delete_prob) / div):
                self.mutate_delete_node(config)
            elif r < ((config.node_add_prob + config.node_delete_prob + config.conn_add_prob) / div):
                self.mutate_add_connection(config)
            elif r < ((config.node_add_prob + config.node_delete_prob + config.conn_add_prob + config.conn_delete_prob) / div):
                self.mutate_delete_connection()
        else:
            if draw() < config.node_add_prob:
                self.mutate_add_node(config)
            if draw() < config.node_delete_prob:
                self.mutate_delete_node(config)
            if draw() < config.conn_add_prob:
                self.mutate_add_connection(config)
            if draw() < config.conn_delete_prob:
                self.mutate_delete_connection()

    def distance(self, other, config):
        if not (config.connection_gene_type is DefaultConnectionGene and config.node_gene_type is DefaultNodeGene):
            return super().distance(other, config)
        weight_c = config.compatibility_weight_coefficient
        disjoint_c = config.compatibility_disjoint_coefficient
        # The same sums in the same order as DefaultGenome.distance and the genes' distance methods.
        node_distance = 0.0
        if self.nodes or other.nodes:
            mine, theirs = self.nodes, other.nodes
            disjoint = sum(1 for k in theirs if k not in mine)
            for k, n1 in mine.items():
                n2 = theirs.get(k)
                if n2 is None:
                    disjoint += 1
                    continue
                d = abs(n1.bias - n2.bias) + abs(n1.response - n2.response)
                d += abs(n1.time_constant - n2.time_constant)
                if n1.activation != n2.activation:
                    d += 1.0
                if n1.aggregation != n2.aggregation:
                    d += 1.0
                node_distance += d * weight_c
            node_distance = (node_distance + (disjoint_c * disjoint)) / max(len(mine), len(theirs))
        connection_distance = 0.0
        if self.connections or other.connections:
            mine, theirs = self.connections, other.connections
            disjoint = sum(1 for k in theirs if k not in mine)
            for k, c1 in mine.items():
                c2 = theirs.get(k)
                if c2 is None:
                    disjoint += 1
                    continue
                d = abs(c1.weight - c2.weight)
                if c1.enabled != c2.enabled:
                    d += 1.0
                connection_distance += d * weight_c
            connection_distance = (connection_distance + (disjoint_c * disjoint)) / max(len(mine), len(theirs))
        return node_distance + connection_distance
