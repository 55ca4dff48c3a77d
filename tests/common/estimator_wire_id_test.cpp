#include "common/fusion/estimator_wire_id.hpp"

#include "common/fusion/estimator_registry.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace reckon {
namespace estimator_wire_id_test {

// The ids nodes and gateways in the field send and obey. Before the table these were the
// positions in the name-sorted registry (estimator_index, printed from the build of
// d5d7335); the table keeps them. This list is literal on purpose: adding an estimator must add a
// line here (with the next free id), and renumbering or reusing an id fails.
const std::vector<std::pair<std::uint32_t, std::string>> kPinnedWireIds = {
    {0, "angular-rate"}, {1, "aqua"},    {2, "complementary"}, {3, "davenport"}, {4, "ekf"},     {5, "famc"},
    {6, "flae"},         {7, "fourati"}, {8, "madgwick"},      {9, "mahony"},    {10, "oleq"},   {11, "quest"},
    {12, "reckon"},      {13, "roleq"},  {14, "saam"},         {15, "tilt"},
};

}  // namespace estimator_wire_id_test

using estimator_wire_id_test::kPinnedWireIds;

TEST(EstimatorWireId, TableIsThePinnedList) {
    const auto table = estimator_wire_ids();
    ASSERT_EQ(table.size(), kPinnedWireIds.size()) << "an estimator was added or removed: pin its id here";
    for (std::size_t i = 0; i < table.size(); ++i) {
        EXPECT_EQ(table[i].id, kPinnedWireIds[i].first) << table[i].name;
        EXPECT_EQ(table[i].name, kPinnedWireIds[i].second) << "id " << table[i].id;
    }
}

TEST(EstimatorWireId, IdsAndNamesAreUniqueAndInIdOrder) {
    std::set<std::uint32_t> ids;
    std::set<std::string> names;
    std::uint32_t previous = 0;
    for (const EstimatorWireId& e : estimator_wire_ids()) {
        EXPECT_TRUE(ids.insert(e.id).second) << "id " << e.id << " given twice";
        EXPECT_TRUE(names.insert(std::string(e.name)).second) << e.name << " has two ids";
        if (&e != estimator_wire_ids().data()) {
            EXPECT_GT(e.id, previous) << e.name;
        }
        previous = e.id;
    }
}

TEST(EstimatorWireId, RegistryAndTableAgree) {
    // Every registered estimator has exactly one id ...
    for (const EstimatorInfo& info : estimator_registry()) {
        int found = 0;
        for (const EstimatorWireId& e : estimator_wire_ids()) found += e.name == info.name ? 1 : 0;
        EXPECT_EQ(found, 1) << info.name << " must have exactly one wire id (common/fusion/estimator_wire_id.cpp)";
    }
    // ... and no id stands for an estimator this build does not have.
    for (const EstimatorWireId& e : estimator_wire_ids()) {
        EXPECT_NE(find_estimator(e.name), nullptr) << "wire id " << e.id << " names '" << e.name << "', not registered";
    }
    EXPECT_EQ(estimator_wire_ids().size(), estimator_registry().size());
}

TEST(EstimatorWireId, LooksUpBothWays) {
    for (const auto& [id, name] : kPinnedWireIds) {
        EXPECT_EQ(estimator_wire_id(name), id) << name;
        const auto back = estimator_name_for_wire_id(id);
        ASSERT_TRUE(back.has_value()) << id;
        EXPECT_EQ(*back, name);
    }
}

TEST(EstimatorWireId, UnknownIdsAndNamesAreReportedNotRead) {
    const auto highest = estimator_wire_ids().back().id;
    for (std::uint32_t id : {highest + 1, highest + 1000, std::numeric_limits<std::uint32_t>::max()}) {
        EXPECT_FALSE(estimator_name_for_wire_id(id).has_value()) << id;
    }
    for (const char* name : {"", "kalman9", "Madgwick", "madgwick "}) {
        EXPECT_FALSE(estimator_wire_id(name).has_value()) << '"' << name << '"';
    }
}

}  // namespace reckon
