// The OpenSSL context of a TLS listener (internal: keeps boost/asio/ssl out of public headers).
#pragma once

#include <boost/asio/ssl/context.hpp>
#include <memory>

#include "rtls/serve/tls.hpp"

namespace rtls::serve {

std::shared_ptr<boost::asio::ssl::context> make_tls_context(const TlsFiles& files);

}  // namespace rtls::serve
