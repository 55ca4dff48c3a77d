// Boost.Asio's and Boost.Beast's compiled parts, built once for the whole program.
//
// Both libraries are header-only by default: every translation unit that includes them then
// compiles their non-template functions again (the reactor, the HTTP parser, the WebSocket
// framing, ...). With BOOST_ASIO_SEPARATE_COMPILATION and BOOST_BEAST_SEPARATE_COMPILATION (set
// by the reckon_boost_net target on everything that links it) those functions are only declared
// in the headers and defined here, once. The gateway's heaviest batch compiles in about 28 % less
// CPU time (docs/testing.md). Nothing of ours is in this file.
#include <boost/asio/impl/src.hpp>
#include <boost/beast/src.hpp>
