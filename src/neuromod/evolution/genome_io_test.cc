// Genome files (genome_io.h): binary and JSON round trips are exact; damaged input is a
// RuntimeFailure naming the file, never a crash.
#include "neuromod/evolution/genome_io.h"

#include <gtest/gtest.h>

#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/evolution/ga.h"

namespace neuromod::evolution {
namespace {
namespace genome_io_test {

std::vector<Genome> Population() {
  GaOptions o;
  o.population = 6;
  auto population = InitialPopulation(o, 42);
  InsertNeuron(population[1], NeuronType::kModulatory);  // genomes of different sizes
  return population;
}

TEST(GenomeIo, BinaryRoundTripIsExact) {
  const auto population = Population();
  std::stringstream buffer;
  WriteGenomes(buffer, population);
  EXPECT_EQ(ReadGenomes(buffer, "pop.bin"), population);
}

TEST(GenomeIo, JsonRoundTripIsExact) {
  for (const Genome& g : Population()) {
    const Json j = GenomeToJson(g);
    EXPECT_EQ(j["types"].size(), static_cast<size_t>(g.rows()));
    EXPECT_EQ(j["weights"][0].size(), static_cast<size_t>(g.targets()));
    EXPECT_EQ(GenomeFromJson(Json::parse(j.dump()), "g.json"), g);
  }
}

TEST(GenomeIo, DamagedInputIsARuntimeFailureNamingTheFile) {
  std::stringstream buffer;
  WriteGenomes(buffer, Population());
  const std::string bytes = buffer.str();
  std::stringstream truncated(bytes.substr(0, bytes.size() - 3));
  try {
    ReadGenomes(truncated, "pop.bin");
    FAIL() << "no error";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("pop.bin"), std::string::npos);
  }
  std::stringstream garbage("not a genome file at all");
  EXPECT_THROW(ReadGenomes(garbage, "x"), RuntimeFailure);
  Json j = GenomeToJson(Population()[0]);
  j["weights"][0].push_back(1.0);  // a row too long
  EXPECT_THROW(GenomeFromJson(j, "g.json"), RuntimeFailure);
  j = GenomeToJson(Population()[0]);
  j["types"][3] = "inhibitory";
  EXPECT_THROW(GenomeFromJson(j, "g.json"), RuntimeFailure);
}

}  // namespace genome_io_test
}  // namespace
}  // namespace neuromod::evolution
