//! The pure core: everything Tandem decides, with no I/O, no clock and no async in it.
//! The shell (command line, later the server) stamps time, persists and sends.
