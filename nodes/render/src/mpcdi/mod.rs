//! VESA MPCDI export and import (placeholder).
