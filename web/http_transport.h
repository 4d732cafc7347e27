// httplib 0.11.4's Server with its connection loop replaced, for two things
// the library cannot be told at run time:
//  - the listen backlog: 0.11.4 listens with a fixed backlog of 5, so a burst
//    of viewers connecting at once is refused by the kernel; set_backlog()
//    listens again on the bound socket with a larger one (Linux allows it);
//  - smuggling: 0.11.4 reads no body on GET and keeps the connection open
//    after refusing a request, so the bytes of a refused request's body are
//    read as the next request. Here a connection ends after an answer that
//    refuses the request itself (400, 408, 411, 413, 414, 431, 5xx) or when
//    a handler asks for it, so what follows a refused request is never run.
#pragma once

#include <httplib.h>

namespace jenga::web {

class HardenedHttp : public httplib::Server {
 public:
  HardenedHttp();

  // listens again on the bound socket with `backlog`; call after bind. False
  // when not bound or the kernel refused.
  bool set_backlog(int backlog);

  // the connection of the request this thread handles now ends after its
  // answer (from a handler or the pre-routing handler)
  static void close_after_response();

  // whether the status refuses the request as a whole (see above)
  static bool ends_connection(int status);

 private:
  bool process_and_close_socket(socket_t sock) override;
};

}  // namespace jenga::web
