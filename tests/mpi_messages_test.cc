// The messages of `symx train` under mpirun (models/src/train_ranks.cc): an
// ensemble's files and summary lines packed by a rank and unpacked by rank 0,
// which writes them, so a malformed message or a name that leaves the output
// folder must be an error, never a file elsewhere. And the world a process
// not started by mpirun sees: rank 0 of 1, with no MPI call.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "symx/common/mpi_world.h"
#include "train_ranks.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

TEST(EnsembleFiles, RoundTripKeepsEveryByteAndTheOrder) {
  EnsembleFiles files;
  std::string binary = "PK\x03\x04";
  binary += std::string("\0\n\xff 12 34\n", 11);
  files.files = {{"a2c_seed001.csv", "episodes,steps\n1,2\n"}, {"a2c_seed001.pt", binary}, {"a2c_seed001.json", ""}};
  files.lines = {"seed   1: eval success  20.0% -> out/a2c_seed001.pt", ""};
  const EnsembleFiles back = UnpackEnsembleFiles(PackEnsembleFiles(files));
  EXPECT_EQ(back.files, files.files);
  EXPECT_EQ(back.lines, files.lines);
  EXPECT_TRUE(UnpackEnsembleFiles("").files.empty());
}

TEST(EnsembleFiles, MalformedMessagesAndNamesOutsideTheFolderAreErrors) {
  EnsembleFiles files;
  files.files = {{"a2c_seed001.pt", "data"}};
  const std::string good = PackEnsembleFiles(files);
  for (const std::string& bad : {good.substr(0, good.size() - 1), good.substr(0, 3), std::string("x 1 1\nab"),
                                 std::string("f 99999999999999999999 1\nab"), std::string("f 1 -1\nab"),
                                 good + "f 2"}) {
    EXPECT_THROW(UnpackEnsembleFiles(bad), std::runtime_error) << bad;
  }
  for (const char* name : {"../a2c_seed001.pt", "sub/a2c.pt", "/etc/passwd", "..", ".", ""}) {
    EnsembleFiles evil;
    evil.files = {{name, "data"}};
    try {
      UnpackEnsembleFiles(PackEnsembleFiles(evil));
      ADD_FAILURE() << "accepted the file name '" << name << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("expected a plain file name")) << name;
    }
  }
}

TEST(EnsembleSeeds, RoundTripAndBadText) {
  const std::vector<uint64_t> seeds = {0, 7, 18446744073709551615ull};
  EXPECT_EQ(ParseSeeds(SeedsText(seeds)), seeds);
  for (const char* bad : {"", "1 x", "-1", "1 2 3z", "99999999999999999999"}) EXPECT_THROW(ParseSeeds(bad), std::runtime_error) << bad;
}

TEST(MpiWorld, WithoutMpirunIsRankZeroOfOne) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "PMIX_RANK"}) unsetenv(name);
  const MpiWorld world;
  EXPECT_EQ(world.rank(), 0);
  EXPECT_EQ(world.size(), 1);
  EXPECT_FALSE(world.distributed());
  bool quiet = true;
  EXPECT_EQ(MpiWorld::MissingMpi(&quiet), "");
  EXPECT_FALSE(quiet);
}

}  // namespace
}  // namespace symx
