#pragma once
// COLMAP 3.8's CREATE statements, verbatim in effect (SQLite stores them without IF NOT EXISTS,
// so a database created here and one made by `colmap database_creator` have equal sqlite_master).

namespace lvba {

constexpr const char* kCreateCamerasTable =
    "CREATE TABLE IF NOT EXISTS cameras   (camera_id            INTEGER  PRIMARY KEY AUTOINCR"
    "EMENT  NOT NULL,    model                INTEGER                             NOT NULL,  "
    "  width                INTEGER                             NOT NULL,    height          "
    "     INTEGER                             NOT NULL,    params               BLOB,    prio"
    "r_focal_length   INTEGER                             NOT NULL);";

constexpr const char* kCreateImagesTable =
    "CREATE TABLE IF NOT EXISTS images   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT "
    "NULL,    name       TEXT                                NOT NULL UNIQUE,    camera_id  I"
    "NTEGER                             NOT NULL,    prior_qw   REAL,    prior_qx   REAL,    "
    "prior_qy   REAL,    prior_qz   REAL,    prior_tx   REAL,    prior_ty   REAL,    prior_tz"
    "   REAL,CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),FOREIGN"
    " KEY(camera_id) REFERENCES cameras(camera_id));CREATE UNIQUE INDEX IF NOT EXISTS index_n"
    "ame ON images(name);";

constexpr const char* kCreateKeypointsTable =
    "CREATE TABLE IF NOT EXISTS keypoints   (image_id  INTEGER  PRIMARY KEY  NOT NULL,    row"
    "s      INTEGER               NOT NULL,    cols      INTEGER               NOT NULL,    d"
    "ata      BLOB,FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);";

constexpr const char* kCreateDescriptorsTable =
    "CREATE TABLE IF NOT EXISTS descriptors   (image_id  INTEGER  PRIMARY KEY  NOT NULL,    r"
    "ows      INTEGER               NOT NULL,    cols      INTEGER               NOT NULL,   "
    " data      BLOB,FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);";

constexpr const char* kCreateMatchesTable =
    "CREATE TABLE IF NOT EXISTS matches   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,    rows  "
    "   INTEGER               NOT NULL,    cols     INTEGER               NOT NULL,    data  "
    "   BLOB);";

constexpr const char* kCreateTwoViewGeometriesTable =
    "CREATE TABLE IF NOT EXISTS two_view_geometries   (pair_id  INTEGER  PRIMARY KEY  NOT NUL"
    "L,    rows     INTEGER               NOT NULL,    cols     INTEGER               NOT NUL"
    "L,    data     BLOB,    config   INTEGER               NOT NULL,    F        BLOB,    E "
    "       BLOB,    H        BLOB,    qvec     BLOB,    tvec     BLOB);";

// Table -> columns every reader relies on (checked on Open).
struct RequiredTable {
  const char* name;
  const char* columns[11];
};
constexpr RequiredTable kRequiredTables[] = {
    {"cameras", {"camera_id", "model", "width", "height", "params", "prior_focal_length"}},
    {"images",
     {"image_id", "name", "camera_id", "prior_qw", "prior_qx", "prior_qy", "prior_qz", "prior_tx",
      "prior_ty", "prior_tz"}},
    {"keypoints", {"image_id", "rows", "cols", "data"}},
    {"descriptors", {"image_id", "rows", "cols", "data"}},
    {"matches", {"pair_id", "rows", "cols", "data"}},
    {"two_view_geometries",
     {"pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec", "tvec"}},
};

}  // namespace lvba
