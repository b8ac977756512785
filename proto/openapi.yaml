openapi: 3.1.0
info:
  title: Vicinity REST API
  version: "1.0.0"
  summary: Scenes and asynchronous, persistent bake jobs of the Vicinity render server.
  description: |
    The REST side of `vicinity serve` (the WebSocket side is proto/vicinity.proto). Base path
    `/api/v1`. Request and response bodies are JSON (UTF-8); errors are
    `application/problem+json` (RFC 9457, schema `Problem`) with a `field` member whenever one
    field of the request is at fault. Every response carries `Cache-Control: no-store`.

    Choices this document makes where the contract (notes/rest-contract.md) leaves room; the
    server and tests/integration/test_rest.py follow them:

    - **Limits are those of `BakeSettings::validate()`**, which the JSON params map onto one to
      one: resolution 1..64, samples 1..65536, hidden_probe 0..64, adaptive.min_samples
      2..samples, gamma > 0, max_distance > 0, light.intensity >= 0, background luminances >= 0.
      Float members are stored as IEEE single precision and answered as the shortest decimal
      that reads back as the same float (so 3.4028235e+38, the largest, is the schemas' maximum: a
      double up to it rounds to that float). A finite JSON number beyond it (it would become
      infinite) or so small that it rounds to 0 where 0 is not allowed is refused like any other
      invalid value (400). `seed` is 0..2^53 (exactly
      representable in JSON). `1e999` and other literals that overflow a double are 400.
    - **Integers** (resolution, samples, seed, hidden_probe, min_samples) must be JSON integers:
      `16.5` and `"16"` are 400 naming the field.
    - **Unknown members** anywhere in a request body are 400 with `field` naming the member's
      path (e.g. `params.colour`); a member given twice is 400 too. `null` is accepted only where
      the schema allows it (max_distance, adaptive, light).
    - **Cross-field rules** (400, field named): adaptive.min_samples <= samples (field
      `params.adaptive.min_samples`); adaptive sampling needs `inside: exact`
      (`params.adaptive`); crop.box.min <= crop.box.max on every axis (`crop.box`);
      crop.attribute.min <= max (`crop.attribute`); crop.attribute.name must be one of the
      scene's attributes (`crop.attribute.name`); light.direction and background.up must be
      non-zero (`params.light.direction`, `params.background.up`). `back_face_fraction` is
      accepted with any `inside` and used only with `inside: back-faces`.
    - **Body size**: a POST body over 65536 bytes is 413 (whatever its content type). A POST
      whose `Content-Type` is not `application/json` (parameters such as `charset=utf-8` are
      allowed) is 415; an empty or non-JSON body is 400 with the byte offset in `detail`; a
      JSON value that is not an object, or a body that is not valid UTF-8, is 400.
    - **Methods**: a method a path does not define is 405 with an `Allow` header listing the
      defined ones (`components/responses/MethodNotAllowed`); an unknown path is 404.
    - **Token**: when the server runs with `--token T` every request needs
      `Authorization: Bearer T` or `?token=T`, else 401. Without `--token` (the default, loopback
      only) no credentials are needed, so no operation requires a security scheme.
    - **Ids**: a scene id is `[A-Za-z0-9._-]+` (the file name's stem, other characters replaced by
      `_`, `-2`, `-3`... appended when taken), and step k of a served series is `<series id>@k`
      (`/scenes/{id}/steps` lists them); a bake id is 16 lowercase hex digits. Anything
      else in a path is simply an unknown id (404).
    - **Dedup** (content address = scene geometry hash + canonical crop + canonical params): a
      request identical to a queued or running job answers 202 with that job and
      `existing: true`; identical to a done job whose file exists, 200 with `existing: true`; a
      failed or cancelled job is baked afresh (202, new id, `existing: false`). Duplicates are
      accepted even when the queue is full.
    - **Cancel** (DELETE): queued -> 200, state `cancelled`; running -> 202 with
      `cancel_requested: true`, the job reaches `cancelled` within about a second and leaves no
      result file; done, failed or cancelled -> 409 with field `state`.
  license:
    name: see the repository
servers:
  - url: /api/v1
    description: relative to the server's own origin, e.g. http://127.0.0.1:8080

tags:
  - name: health
  - name: scenes
  - name: data
  - name: bakes

paths:
  /health:
    get:
      operationId: getHealth
      tags: [health]
      summary: Liveness and a summary of the server's scenes and bakes.
      responses:
        "200":
          description: The server is up.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
        "401": {$ref: "#/components/responses/Unauthorized"}

  /scenes:
    get:
      operationId: listScenes
      tags: [scenes]
      summary: Every loaded scene, the startup scene first, then in load order.
      responses:
        "200":
          description: The scenes.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema:
                type: object
                required: [scenes]
                properties:
                  scenes:
                    type: array
                    minItems: 1
                    items: {$ref: "#/components/schemas/Scene"}
        "401": {$ref: "#/components/responses/Unauthorized"}
    post:
      operationId: loadScene
      tags: [scenes]
      summary: Load a file from the --data directory as a new scene.
      description: |
        `path` is relative to the --data directory; an absolute path is accepted only when it
        lies inside it. A path that resolves outside it (`..`, symlinks) is 403 with field
        `path`, and so is any path when the server has no --data. A file that is already loaded
        (the same resolved path) answers 200 with its scene. Loading is synchronous.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/LoadSceneRequest"}
            examples:
              relative:
                value: {path: "runs/fireball.ply"}
      responses:
        "200":
          description: The file was already loaded; its scene.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Scene"}
        "201":
          description: Loaded as a new scene.
          headers:
            Location: {$ref: "#/components/headers/SceneLocation"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Scene"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}

  /scenes/{sceneId}:
    parameters:
      - $ref: "#/components/parameters/SceneId"
    get:
      operationId: getScene
      tags: [scenes]
      summary: One scene.
      responses:
        "200":
          description: The scene.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Scene"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /scenes/{sceneId}/steps:
    parameters:
      - $ref: "#/components/parameters/SceneId"
    get:
      operationId: listSteps
      tags: [scenes]
      summary: The steps of a series of timesteps, in order.
      description: |
        From the series' index (one header-only pass over the source, kept in the state
        directory and keyed by each file's size, mtime and inode). `problems` lists what was
        left out or warned about, each naming file and line (a truncated last step, steps whose
        columns differ, timesteps out of order). A scene that is not a series is 404.
      responses:
        "200":
          description: The steps.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SeriesSteps"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /data:
    get:
      operationId: listDataFiles
      tags: [data]
      summary: The loadable files under --data.
      description: |
        Recursive, sorted by path; regular files with an extension `vicinity` loads (.csv, .ply,
        .xyz, .extxyz, .lammpstrj, .dump, .data, ...). Without --data the list is empty.
      responses:
        "200":
          description: The files.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema:
                type: object
                required: [files]
                properties:
                  files:
                    type: array
                    items: {$ref: "#/components/schemas/DataFile"}
        "401": {$ref: "#/components/responses/Unauthorized"}

  /bakes:
    get:
      operationId: listBakes
      tags: [bakes]
      summary: Every bake job, oldest first, optionally only those in one state.
      parameters:
        - name: state
          in: query
          required: false
          schema: {$ref: "#/components/schemas/BakeState"}
      responses:
        "200":
          description: The jobs.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema:
                type: object
                required: [bakes]
                properties:
                  bakes:
                    type: array
                    items: {$ref: "#/components/schemas/Bake"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
    post:
      operationId: submitBake
      tags: [bakes]
      summary: Submit a bake of a scene (or a crop of it), or of a range of a series' steps.
      description: |
        New, or identical to a queued or running job: 202 (`existing` tells which). Identical
        to a done job whose result file exists: 200 with that job, `existing: true`.
        A series' step is baked as the scene `<series>@<k>`. With `steps` (and `scene` a series'
        id) every step of the range gets its job, answered as `bakes` (202, or 200 when every
        one was done before; `Location` is the first step's job); every step is loaded and
        its crop checked before any job is queued, so a bad range or crop queues nothing.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/BakeRequest"}
            examples:
              minimal:
                value: {scene: "fireball"}
              cropped:
                value:
                  scene: fireball
                  crop: {box: {min: [-1, -1, -1], max: [1, 1, 0.1]}}
                  params: {resolution: 8, samples: 16, seed: 3, light: {direction: [1, 0, 1], intensity: 0.8}}
      responses:
        "200":
          description: An identical bake is done; that job (`existing` is true).
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: "#/components/schemas/SubmittedBake"
                  - $ref: "#/components/schemas/SubmittedStepBakes"
        "202":
          description: Queued (a new job), or an identical job is queued or running (`existing` true).
          headers:
            Location: {$ref: "#/components/headers/BakeLocation"}
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: "#/components/schemas/SubmittedBake"
                  - $ref: "#/components/schemas/SubmittedStepBakes"
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "429": {$ref: "#/components/responses/TooManyRequests"}

  /bakes/{bakeId}:
    parameters:
      - $ref: "#/components/parameters/BakeId"
    get:
      operationId: getBake
      tags: [bakes]
      summary: One bake job.
      responses:
        "200":
          description: The job.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Bake"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    delete:
      operationId: cancelBake
      tags: [bakes]
      summary: Cancel a queued or running bake.
      responses:
        "200":
          description: The job was queued and is now cancelled.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Bake"}
        "202":
          description: The job is running; `cancel_requested` is true and it stops within about a second.
          headers:
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Bake"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}

  /bakes/{bakeId}/result:
    parameters:
      - $ref: "#/components/parameters/BakeId"
    get:
      operationId: getBakeResult
      tags: [bakes]
      summary: The OpenEXR texture file of a done bake.
      description: |
        Byte for byte the file `vicinity bake` writes for the same scene, crop and parameters.
      responses:
        "200":
          description: The OpenEXR file.
          headers:
            Content-Disposition:
              description: '`attachment; filename="{id}.exr"`'
              required: true
              schema:
                type: string
                pattern: '^attachment; filename="[0-9a-f]{16}\.exr"$'
            Cache-Control: {$ref: "#/components/headers/CacheControl"}
          content:
            image/x-exr:
              schema:
                type: string
                contentMediaType: image/x-exr
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}

components:
  parameters:
    SceneId:
      name: sceneId
      in: path
      required: true
      description: A scene id as GET /scenes lists it; a series' step is `<series id>@<step index>`.
      schema:
        type: string
        pattern: '^[A-Za-z0-9._-]+(@[0-9]+)?$'
        maxLength: 255
    BakeId:
      name: bakeId
      in: path
      required: true
      description: A bake job id (16 lowercase hex digits).
      schema:
        type: string
        pattern: '^[0-9a-f]{16}$'

  headers:
    CacheControl:
      description: Always `no-store`.
      required: true
      schema:
        type: string
        const: no-store
    SceneLocation:
      description: The new scene's URL, `/api/v1/scenes/{id}`.
      required: true
      schema:
        type: string
        pattern: '^/api/v1/scenes/[A-Za-z0-9._-]+$'
    BakeLocation:
      description: The job's URL, `/api/v1/bakes/{id}`.
      required: true
      schema:
        type: string
        pattern: '^/api/v1/bakes/[0-9a-f]{16}$'
    RetryAfter:
      description: Seconds to wait before submitting again (5).
      required: true
      schema:
        type: string
        pattern: '^[0-9]+$'
    Allow:
      description: The methods the path defines, comma-separated.
      required: true
      schema:
        type: string
        pattern: '^[A-Z]+(, ?[A-Z]+)*$'

  responses:
    BadRequest:
      description: |
        Invalid field (named in `field`), malformed JSON (`detail` names the byte offset),
        unknown member (named in `field`), or an unparseable scene file (POST /scenes: the
        loader's message with file, line and column; field `path`).
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unauthorized:
      description: The server runs with --token and the request did not carry it.
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Forbidden:
      description: The path resolves outside the --data directory, or the server has no --data (field `path`).
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    NotFound:
      description: Unknown scene, bake or file (field `scene` or `path` where the id came from the body).
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    MethodNotAllowed:
      description: The path exists but does not define this method.
      headers:
        Allow: {$ref: "#/components/headers/Allow"}
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Conflict:
      description: The job's state does not allow this (cancel a finished job; the result of a job not done); field `state`.
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    PayloadTooLarge:
      description: The body is over 65536 bytes.
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    UnsupportedMediaType:
      description: The body's Content-Type is not application/json.
      headers:
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    TooManyRequests:
      description: The bake queue is full (--max-queued jobs queued); retry after Retry-After seconds.
      headers:
        Retry-After: {$ref: "#/components/headers/RetryAfter"}
        Cache-Control: {$ref: "#/components/headers/CacheControl"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}

  securitySchemes:
    bearerToken:
      type: http
      scheme: bearer
      description: The --token value, needed only when the server was started with --token.
    queryToken:
      type: apiKey
      in: query
      name: token
      description: The --token value as a query parameter (for clients that cannot set headers).

  schemas:
    Problem:
      type: object
      description: RFC 9457 problem details.
      required: [type, title, status, detail]
      properties:
        type: {type: string, description: "`about:blank`"}
        title: {type: string, minLength: 1, description: The status's reason phrase.}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string, minLength: 1, description: "What is wrong, naming the field and the bad value."}
        field:
          type: string
          minLength: 1
          description: |
            The one field at fault, as a dotted path: `params.samples`, `crop.box.min`,
            `params.light.direction`, `scene`, `path`, `state`.

    Vec3:
      type: array
      items: {type: number}
      minItems: 3
      maxItems: 3
    Float32NonNegative:
      type: number
      minimum: 0
      maximum: 3.4028235e+38
    Float32Positive:
      type: number
      exclusiveMinimum: 0
      maximum: 3.4028235e+38

    Health:
      type: object
      required: [status, server, uptime_s, scenes, bakes]
      properties:
        status: {type: string, const: ok}
        server: {type: string, pattern: '^vicinity '}
        uptime_s: {type: number, minimum: 0}
        scenes: {type: integer, minimum: 1}
        bakes:
          type: object
          required: [queued, running]
          properties:
            queued: {type: integer, minimum: 0}
            running: {type: integer, minimum: 0}

    Scene:
      type: object
      required: [id, source, count, hash, bounds, attributes, textures]
      properties:
        id: {type: string, pattern: '^[A-Za-z0-9._-]+(@[0-9]+)?$', description: "A series' step is `<series id>@<step index>`."}
        source: {type: string, minLength: 1, description: The absolute path it was loaded from (a series' step - the step's file).}
        format: {type: string, description: "What the loader read, as `vicinity info` says it (e.g. `ply binary_little_endian`, `csv`)."}
        count: {type: integer, minimum: 0}
        hash: {type: string, pattern: '^[0-9a-f]{16}$', description: The geometry hash (positions and radii).}
        bounds:
          type: object
          description: Of the spheres (centre +- radius), absolute coordinates.
          required: [min, max]
          properties:
            min: {$ref: "#/components/schemas/Vec3"}
            max: {$ref: "#/components/schemas/Vec3"}
        attributes:
          type: array
          items:
            type: object
            required: [name, min, max]
            properties:
              name: {type: string, minLength: 1}
              min: {type: number, description: over finite values (0 when there are none)}
              max: {type: number}
              labels:
                type: array
                items: {type: string}
                description: A categorical attribute's labels (element, residue name, ...); its values are indices into them. Absent for numeric attributes.
        textures:
          type: object
          description: The scene's own textures (--textures); available false otherwise (crop "" and resolution 0).
          required: [available, crop, resolution]
          properties:
            available: {type: boolean}
            crop: {type: string}
            resolution: {type: integer, minimum: 0, maximum: 64}
        radius_warning:
          type: [string, "null"]
          description: Set when the radius looks wrong (the median sphere overlaps more than 12 others, so the scene renders as one blob; check --radius and its unit); null otherwise.
        series:
          type: object
          description: |
            Set for a series of timesteps (serve --scene with a multi-step dump or XYZ file, a
            pattern or a directory) and for each of its steps. The series' own entry describes
            its initial step (count, bounds, attributes); `/scenes/{id}/steps` lists the steps.
          required: [id, step, steps, follow]
          properties:
            id: {type: string, pattern: '^[A-Za-z0-9._-]+$'}
            step: {type: integer, minimum: 0, description: "The step this entry describes."}
            steps: {type: integer, minimum: 1}
            follow: {type: boolean, description: "serve --follow: steps a running simulation appends are picked up."}

    LoadSceneRequest:
      type: object
      additionalProperties: false
      required: [path]
      properties:
        path:
          type: string
          minLength: 1
          description: Relative to --data (or absolute inside it).

    DataFile:
      type: object
      required: [path, bytes, scene]
      properties:
        path: {type: string, minLength: 1, description: "Relative to --data, slash-separated."}
        bytes: {type: integer, minimum: 0}
        scene:
          type: [string, "null"]
          description: The id of the scene loaded from it, null when not loaded.

    # ---- bakes ----

    BakeState:
      type: string
      enum: [queued, running, done, failed, cancelled]

    CropRequest:
      type: object
      additionalProperties: false
      description: Both parts optional; absent or {} = every particle.
      properties:
        box:
          type: object
          additionalProperties: false
          required: [min, max]
          description: Keeps particles whose centre is inside (min <= max on every axis).
          properties:
            min: {$ref: "#/components/schemas/Vec3"}
            max: {$ref: "#/components/schemas/Vec3"}
        attribute:
          type: object
          additionalProperties: false
          required: [name]
          description: Keeps particles with min <= value <= max (single precision), or, for a categorical attribute, those with one of `labels` (then without min and max).
          properties:
            name: {type: string, minLength: 1}
            min: {type: number}
            max: {type: number}
            labels:
              type: array
              minItems: 1
              items: {type: string}
              description: Non-empty labels without ',' (others get 400 naming crop.attribute.labels[i]).

    UniformBackground:
      type: object
      additionalProperties: false
      required: [kind]
      properties:
        kind: {const: uniform}
        value:
          $ref: "#/components/schemas/Float32NonNegative"
          description: Luminance of escaping rays (default 1).
    SkyBackground:
      type: object
      additionalProperties: false
      required: [kind]
      properties:
        kind: {const: sky}
        up:
          $ref: "#/components/schemas/Vec3"
          description: Non-zero (default [0, 0, 1]).
        top:
          $ref: "#/components/schemas/Float32NonNegative"
          description: Luminance straight up (default 1).
        bottom:
          $ref: "#/components/schemas/Float32NonNegative"
          description: Luminance straight down (default 0.2).

    AdaptiveRequest:
      type: object
      additionalProperties: false
      required: [tolerance]
      properties:
        tolerance:
          $ref: "#/components/schemas/Float32Positive"
          description: Stop a texel once the standard error of its mean is below this.
        min_samples:
          type: integer
          minimum: 2
          maximum: 65536
          description: Rays per texel before the first check (default 16); at most `samples`.

    LightRequest:
      type: object
      additionalProperties: false
      required: [direction]
      properties:
        direction:
          $ref: "#/components/schemas/Vec3"
          description: Towards the light, world frame; finite and non-zero; kept as given (not normalised).
        intensity:
          $ref: "#/components/schemas/Float32NonNegative"
          description: Default 1.

    BakeParamsRequest:
      type: object
      additionalProperties: false
      description: Every member optional; the defaults are those of `vicinity bake`.
      properties:
        resolution: {type: integer, minimum: 1, maximum: 64, default: 16, description: texels per side}
        samples: {type: integer, minimum: 1, maximum: 65536, default: 49, description: rays per texel}
        seed: {type: integer, minimum: 0, maximum: 9007199254740992, default: 0}
        background:
          oneOf:
            - $ref: "#/components/schemas/UniformBackground"
            - $ref: "#/components/schemas/SkyBackground"
        gamma:
          $ref: "#/components/schemas/Float32Positive"
          default: 2
        max_distance:
          description: Rays stop after this many radii; null = unbounded (default).
          oneOf:
            - type: "null"
            - $ref: "#/components/schemas/Float32Positive"
        adaptive:
          description: Adaptive sampling; null = off (default).
          oneOf:
            - type: "null"
            - $ref: "#/components/schemas/AdaptiveRequest"
        hidden_probe: {type: integer, minimum: 0, maximum: 64, default: 0, description: probe rays per texel (0 off)}
        inside:
          type: string
          enum: [exact, back-faces, "off"]
          default: exact
        back_face_fraction:
          type: number
          exclusiveMinimum: 0
          maximum: 1
          default: 0.5
          description: Used only with inside = back-faces.
        light:
          description: Baked direct light; null = none (default).
          oneOf:
            - type: "null"
            - $ref: "#/components/schemas/LightRequest"

    BakeRequest:
      type: object
      additionalProperties: false
      required: [scene]
      properties:
        scene: {type: string, minLength: 1, description: "A scene id (GET /scenes); a series' step `<series>@<k>`; with `steps`, a series' id."}
        crop: {$ref: "#/components/schemas/CropRequest"}
        params: {$ref: "#/components/schemas/BakeParamsRequest"}
        steps:
          type: object
          additionalProperties: false
          description: One job per step first..last (inclusive) of the series `scene`; at most the queue's limit (--max-queued) at once.
          required: [first, last]
          properties:
            first: {type: integer, minimum: 0}
            last: {type: integer, minimum: 0}

    BakeParams:
      type: object
      description: The normalised params of a job, every member present.
      required: [resolution, samples, seed, background, gamma, max_distance, adaptive, hidden_probe, inside,
                 back_face_fraction, light]
      properties:
        resolution: {type: integer, minimum: 1, maximum: 64}
        samples: {type: integer, minimum: 1, maximum: 65536}
        seed: {type: integer, minimum: 0, maximum: 9007199254740992}
        background:
          oneOf:
            - type: object
              required: [kind, value]
              properties:
                kind: {const: uniform}
                value: {$ref: "#/components/schemas/Float32NonNegative"}
            - type: object
              required: [kind, up, top, bottom]
              properties:
                kind: {const: sky}
                up: {$ref: "#/components/schemas/Vec3"}
                top: {$ref: "#/components/schemas/Float32NonNegative"}
                bottom: {$ref: "#/components/schemas/Float32NonNegative"}
        gamma: {$ref: "#/components/schemas/Float32Positive"}
        max_distance:
          oneOf:
            - type: "null"
            - $ref: "#/components/schemas/Float32Positive"
        adaptive:
          oneOf:
            - type: "null"
            - type: object
              required: [tolerance, min_samples]
              properties:
                tolerance: {$ref: "#/components/schemas/Float32Positive"}
                min_samples: {type: integer, minimum: 2, maximum: 65536}
        hidden_probe: {type: integer, minimum: 0, maximum: 64}
        inside: {type: string, enum: [exact, back-faces, "off"]}
        back_face_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
        light:
          oneOf:
            - type: "null"
            - type: object
              required: [direction, intensity]
              properties:
                direction: {$ref: "#/components/schemas/Vec3"}
                intensity: {$ref: "#/components/schemas/Float32NonNegative"}

    Bake:
      type: object
      required: [id, url, scene, crop, params, key, state, progress, particles_done, rays, rays_per_second, eta_s,
                 error, cancel_requested, created, started, finished]
      properties:
        id: {type: string, pattern: '^[0-9a-f]{16}$'}
        url: {type: string, pattern: '^/api/v1/bakes/[0-9a-f]{16}$'}
        result_url:
          type: string
          pattern: '^/api/v1/bakes/[0-9a-f]{16}/result$'
          description: Present exactly when state is done.
        scene: {type: string, pattern: '^[A-Za-z0-9._-]+(@[0-9]+)?$'}
        crop:
          type: string
          minLength: 1
          description: Canonical crop ("all", "box lo..hi", "attribute NAME in [lo, hi]", "attribute NAME in {A,B}"), as in texture files and Welcome.textures.crop.
        params: {$ref: "#/components/schemas/BakeParams"}
        key: {type: string, pattern: '^[0-9a-f]{16}\|', description: "content address: scene hash|crop|canonical params"}
        state: {$ref: "#/components/schemas/BakeState"}
        progress: {type: number, minimum: 0, maximum: 1}
        particles_done: {type: integer, minimum: 0}
        rays: {type: integer, minimum: 0}
        rays_per_second: {type: number, minimum: 0, description: 0 when unknown}
        eta_s:
          type: [number, "null"]
          minimum: 0
          description: Seconds left; null when unknown or not running.
        error: {type: string, description: Why it failed or was cancelled; empty otherwise.}
        cancel_requested: {type: boolean}
        created: {type: string, format: date-time}
        started: {type: [string, "null"], format: date-time}
        finished: {type: [string, "null"], format: date-time}
      allOf:
        - if:
            required: [state]
            properties: {state: {const: done}}
          then:
            required: [result_url]
          else:
            not: {required: [result_url]}
        - if:
            required: [state]
            properties: {state: {const: queued}}
          then:
            properties: {started: {type: "null"}, finished: {type: "null"}}

    SubmittedStepBakes:
      type: object
      description: POST /bakes with `steps`, one job per step in order.
      required: [bakes, existing]
      properties:
        bakes:
          type: array
          minItems: 1
          items: {$ref: "#/components/schemas/Bake"}
        existing: {type: integer, minimum: 0, description: "Of those, how many already existed (queued, running or done)."}

    SeriesSteps:
      type: object
      required: [series, source, follow, steps, problems]
      properties:
        series: {type: string, pattern: '^[A-Za-z0-9._-]+$'}
        source: {type: string, description: "The file, pattern or directory as serve --scene named it."}
        follow: {type: boolean}
        steps:
          type: array
          items:
            type: object
            required: [index, scene, timestep, time, count, file]
            properties:
              index: {type: integer, minimum: 0}
              scene: {type: string, description: "The step's scene id `<series>@<index>` (GET /scenes/{id}, bakes)."}
              timestep: {type: [integer, "null"], description: "LAMMPS ITEM: TIMESTEP, XYZ step=/timestep=, a numbered file's number."}
              time: {type: [number, "null"], description: "Simulation time where the file gives one (extended XYZ Time=)."}
              count: {type: [integer, "null"], minimum: 0, description: "Particles the step declares; null where the format does not say up front."}
              file: {type: string}
        problems:
          type: array
          items: {type: string}

    SubmittedBake:
      description: A Bake as POST /bakes answers it, with `existing`.
      allOf:
        - $ref: "#/components/schemas/Bake"
        - type: object
          required: [existing]
          properties:
            existing: {type: boolean, description: "true: an identical job already existed (queued, running or done)"}
