#include "gateway/command_book.hpp"

#include "test_db.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace reckon::gateway {
namespace {

namespace v1 = wire::v1;

class CommandBookTest : public ::testing::Test {
protected:
    void SetUp() override {
        for (std::uint16_t node : {1, 3}) {
            Fix f;
            f.node_id = node;
            store.append(f, 10);
        }
    }
    testing::TempDir dir;
    Store store{dir.path() / "gw.db"};
};

TEST_F(CommandBookTest, CommandIsPendingUntilItsAck) {
    CommandBook book(store);
    EXPECT_FALSE(book.pending(1));  // nothing queued
    const auto& e = book.issue(1, v1::CommandCode::start_recording, 0, 1000);
    EXPECT_EQ(e.command.seq, 1u);
    EXPECT_EQ(e.state, CommandBook::State::pending);
    ASSERT_TRUE(book.pending(1));
    EXPECT_EQ(*book.pending(1), (v1::NodeCommand{1, v1::CommandCode::start_recording, 0}));
    EXPECT_FALSE(book.pending(3));
    book.on_ack(1, {1, v1::AckResult::done}, 1300);
    EXPECT_FALSE(book.pending(1));
    ASSERT_TRUE(book.entry(1));
    EXPECT_EQ(book.entry(1)->state, CommandBook::State::acked);
    EXPECT_EQ(book.entry(1)->acked_ms, 1300);
    EXPECT_FALSE(book.entry(2));
}

TEST_F(CommandBookTest, ANewerWishReplacesAPendingOneAndAnOldAckChangesNothing) {
    CommandBook book(store);
    book.issue(3, v1::CommandCode::start_recording, 0, 10);
    const auto& e = book.issue(3, v1::CommandCode::set_fix_interval, 25, 20);
    EXPECT_EQ(e.command.seq, 2u);
    book.on_ack(3, {1, v1::AckResult::done}, 30);  // the replaced command, carried out late
    ASSERT_TRUE(book.pending(3));
    EXPECT_EQ(book.pending(3)->seq, 2u);
    EXPECT_EQ(book.pending(3)->argument, 25u);
    book.on_ack(3, {2, v1::AckResult::refused}, 40);
    EXPECT_EQ(book.entry(3)->state, CommandBook::State::refused);
    EXPECT_FALSE(book.pending(3));
    book.on_ack(3, {2, v1::AckResult::done}, 50);  // a re-ack does not turn refused into acked
    EXPECT_EQ(book.entry(3)->state, CommandBook::State::refused);
}

TEST_F(CommandBookTest, SeqsArePersistedAndNeverReused) {
    {
        CommandBook book(store);
        EXPECT_EQ(book.issue(1, v1::CommandCode::start_recording, 0, 1).command.seq, 1u);
        EXPECT_EQ(book.issue(1, v1::CommandCode::stop_recording, 0, 2).command.seq, 2u);
    }
    // A restarted gateway (a new book over the same database) numbers on.
    CommandBook book(store);
    EXPECT_EQ(book.issue(1, v1::CommandCode::start_recording, 0, 3).command.seq, 3u);
    EXPECT_EQ(store.last_command_seq(1), 3u);
    // The node acks a number this database never issued (it was replaced): no later command
    // reuses it.
    book.on_ack(3, {41, v1::AckResult::done}, 4);
    EXPECT_EQ(book.issue(3, v1::CommandCode::stop_recording, 0, 5).command.seq, 42u);
}

TEST_F(CommandBookTest, BadArgumentsAndUnknownNodesAreRefusedWithoutSpendingASeq) {
    CommandBook book(store);
    EXPECT_THROW(book.issue(1, v1::CommandCode::set_fix_interval, 0, 1), std::invalid_argument);
    EXPECT_THROW(book.issue(1, v1::CommandCode::start_recording, 5, 1), std::invalid_argument);
    EXPECT_THROW(book.issue(77, v1::CommandCode::start_recording, 0, 1), StoreError);
    EXPECT_EQ(store.last_command_seq(1), 0u);
    EXPECT_FALSE(book.entry(1));
}

TEST(CommandBookNames, ActionsAndStates) {
    EXPECT_EQ(CommandBook::action_name(v1::CommandCode::start_recording), "start");
    EXPECT_EQ(CommandBook::action_name(v1::CommandCode::stop_recording), "stop");
    EXPECT_EQ(CommandBook::action_name(v1::CommandCode::set_fix_interval), "set_fix_interval");
    EXPECT_EQ(CommandBook::action_name(v1::CommandCode::set_estimator), "set_estimator");
    EXPECT_EQ(CommandBook::state_name(CommandBook::State::refused), "refused");
}

}  // namespace
}  // namespace reckon::gateway
