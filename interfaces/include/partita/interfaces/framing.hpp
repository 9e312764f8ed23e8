#pragma once
// How a message travels from a participant to the coupler (PROTOCOL.md section 1): in ZeroMQ
// frames of at most kFrameBytes. A message up to kFrameBytes is one frame, as always; a longer
// one is sent as consecutive frames of exactly kFrameBytes (the last one shorter), the first
// starting with the header, whose body length counts the whole message.
//
// Why: ZeroMQ reads a whole frame, up to ZMQ_MAXMSGSIZE, before the coupler can see who sent
// it, and that limit is one per socket, not per peer. With every frame small, the coupler reads
// at most one frame of a peer before it has checked that peer's token (a Hello carries its name
// and token in its first frame) and drops the rest of a refused message unread, so a peer
// without the token cannot make it hold more than a frame per queued slot of its connection.
#include <cstddef>

namespace partita::wire {

inline constexpr std::size_t kFrameBytes = std::size_t{1} << 20;  // 1 MiB
// Frames of one connection the coupler's socket queues before it stops reading it (ZMQ_RCVHWM):
// with the frame being decoded, at most 2 frames (2 MiB) a connection between two reads of the
// hub, whoever sends them (16 frames let a peer without the token park 17 MiB a connection;
// tests/interfaces/test_hub_stranger_queue.cpp). A participant's longer message waits for the
// hub to read each frame: ZeroMQ holds the sender back, it drops nothing.
inline constexpr int kReceiveQueueFrames = 1;

}  // namespace partita::wire
