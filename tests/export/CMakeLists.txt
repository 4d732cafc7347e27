# issue 8: exporting sessions to video (web/session_export, web/export_jobs,
# app/cmd_export). The CLI and job tests run the jenga executable.
jenga_add_test(session_export_test session_export_test.cpp jenga_web jenga_robots_io)
