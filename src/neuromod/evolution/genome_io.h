// Saving and loading genomes (thesis §3.4.2; the reference pickles its genome dicts per
// generation, dlpbc/penn-a 1f11e03 `core/persistence.py`): a binary population file for
// checkpoints (exact doubles, so a resumed run continues bit-identically) and a readable JSON
// form for the best genome a run leaves behind.
//
// Binary layout (little-endian host order): "NMGENOME" magic, uint32 version 1, uint64 count,
// then per genome int32 num_inputs, int32 num_outputs, int32 rows, rows type bytes, rows ×
// (rows − num_inputs − 1) weight doubles (row-major), 5 rule doubles.
#ifndef NEUROMOD_EVOLUTION_GENOME_IO_H_
#define NEUROMOD_EVOLUTION_GENOME_IO_H_

#include <iosfwd>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/evolution/genome.h"

namespace neuromod::evolution {

void WriteGenomes(std::ostream& out, const std::vector<Genome>& genomes);
// Throws RuntimeFailure naming `file` on a truncated or malformed stream.
std::vector<Genome> ReadGenomes(std::istream& in, const std::string& file);

// {"num_inputs", "num_outputs", "types": ["standard"|"modulatory", ...] (one per row),
//  "weights": [[...] per row], "rule": {"A","B","C","D","eta"}} — genes, not the phenotype.
Json GenomeToJson(const Genome& genome);
// Throws RuntimeFailure naming `file` and the key on malformed input.
Genome GenomeFromJson(const Json& json, const std::string& file);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_GENOME_IO_H_
